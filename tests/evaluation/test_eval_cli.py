import csv
import json
import subprocess
import sys
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[2]
SUMMARY_KEYS = {
    "simulations", "time_per_simulation_s", "total_time_s", "max_speed_mps",
    "min_moving_speed_mps", "mean_speed_mps", "halts_single", "halts_multiple_separate",
    "halts_multiple_overlapping", "deadlocks", "collisions", "success_rate",
}  # fmt: skip


def test_quick_paper_protocol_writes_every_report_file(tmp_path: Path) -> None:
    out = tmp_path / "table1"
    command = [
        sys.executable, "-m", "corca_env.cli", "eval",
        "--experiment", str(REPO / "configs/experiments/paper_table1.yaml"),
        "--quick", "--out", str(out), "--workers", "2",
    ]  # fmt: skip
    result = subprocess.run(command, capture_output=True, text=True, timeout=300, check=False)
    assert result.returncode == 0, result.stderr
    for name in (
        "config.yaml", "episodes.jsonl", "summary.json", "summary.csv", "table.md",
        "speed_histogram.png", "halts.png", "trajectories.png", "episode.mp4",
    ):  # fmt: skip
        assert (out / name).stat().st_size > 0, name
    assert not list(out.rglob("*.tmp")), "no temporary file may be left behind"
    config = yaml.safe_load((out / "config.yaml").read_text())
    assert config["experiment"]["scenario"] == "roaming"
    assert config["env"]["finish_mode"] == "roam"
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary) == {"ORCA", "C-ORCA"}
    for policy in ("ORCA", "C-ORCA"):
        assert set(summary[policy]) >= SUMMARY_KEYS
        assert summary[policy]["simulations"] == 2
        assert summary[policy]["success_rate"] is None  # roaming has no fixed task
    episodes = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
    assert [(e["policy"], e["episode"]) for e in episodes] == [
        ("ORCA", 0), ("ORCA", 1), ("C-ORCA", 0), ("C-ORCA", 1),
    ]  # fmt: skip
    assert all(e["duration_s"] == 60.0 for e in episodes)
    rows = list(csv.DictReader((out / "summary.csv").open()))
    assert [row["policy"] for row in rows] == ["ORCA", "C-ORCA"]
    table = (out / "table.md").read_text()
    assert "| Several robots halt at one location (deadlock or collision) |" in table
    assert "| 252 |" in table and "| 0 |" in table  # the paper's values stand beside ours
    assert "C-ORCA (paper, not comparable)" in table  # --quick is not the paper's 120 x 3600 s
    assert "not comparable" in result.stderr


def test_bad_input_exits_with_a_clear_error(tmp_path: Path) -> None:
    command = [
        sys.executable,
        "-m",
        "corca_env.cli",
        "eval",
        "--scenario",
        "crossing",
        "--policy",
        "orka",
        "--out",
        str(tmp_path),
    ]
    result = subprocess.run(command, capture_output=True, text=True, timeout=120, check=False)
    assert result.returncode == 2
    assert "unknown policy 'orka'; did you mean 'orca'?" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.stderr


def test_render_writes_a_video(tmp_path: Path) -> None:
    target = tmp_path / "clip.mp4"
    command = [
        sys.executable, "-m", "corca_env.cli", "render", "--scenario", "crossing",
        "--policy", "orca", "--duration-s", "3", "--out", str(target),
    ]  # fmt: skip
    result = subprocess.run(command, capture_output=True, text=True, timeout=120, check=False)
    assert result.returncode == 0, result.stderr
    assert target.stat().st_size > 1000
    assert "31 frames" in result.stdout
