import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pymunk
import pytest

from corca_env.config import ConfigError
from corca_env.evaluation import Experiment, PolicySpec, evaluate, runner

EXPERIMENT = Experiment(
    name="tiny",
    scenario="crossing",
    policies=(PolicySpec("orca", label="ORCA"), PolicySpec("goal_seek")),
    episodes=3,
    duration_s=8.0,
    video_s=0.0,
)


def _episodes(out: Path) -> list[dict]:
    rows = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
    for row in rows:
        row.pop("wall_time_s")
    return rows


def test_results_do_not_depend_on_worker_count(tmp_path: Path) -> None:
    evaluate(EXPERIMENT, tmp_path / "one", workers=1, plots_on=False, video=False)
    evaluate(EXPERIMENT, tmp_path / "two", workers=2, plots_on=False, video=False)
    assert _episodes(tmp_path / "one") == _episodes(tmp_path / "two")


def test_interrupted_run_resumes_only_missing_episodes(tmp_path: Path) -> None:
    out = tmp_path / "run"
    first = evaluate(EXPERIMENT, out, plots_on=False, video=False)
    missing = out / "episodes" / "goal_seek" / "00001.json"
    kept = out / "episodes" / "ORCA" / "00000.json"
    kept_before = kept.read_text()
    missing.unlink()
    second = evaluate(EXPERIMENT, out, plots_on=False, video=False)
    assert missing.exists() and kept.read_text() == kept_before
    for policy in first:
        assert first[policy]["deadlocks"] == second[policy]["deadlocks"]
        assert first[policy]["mean_speed_mps"] == second[policy]["mean_speed_mps"]


def test_a_folder_of_another_experiment_is_refused(tmp_path: Path) -> None:
    evaluate(EXPERIMENT, tmp_path, plots_on=False, video=False)
    other = Experiment(
        scenario="doorway", policies=(PolicySpec("goal_seek"),), episodes=1, duration_s=5.0
    )
    with pytest.raises(ConfigError, match="different experiment"):
        evaluate(other, tmp_path, plots_on=False, video=False)


def test_experiment_files_are_strict(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text("scenario: roaming\nepisods: 3\n")
    with pytest.raises(ConfigError, match="did you mean 'episodes'"):
        Experiment.from_yaml(path)


def _environments(out: Path) -> list[dict[str, Any]]:
    return list(json.loads((out / "environment.json").read_text())["runs"])


def test_a_report_records_the_software_that_computed_it(tmp_path: Path) -> None:
    evaluate(EXPERIMENT, tmp_path, plots_on=False, video=False)
    (run,) = _environments(tmp_path)
    assert run["packages"]["numpy"] == np.__version__
    assert run["packages"]["pymunk"] == pymunk.version
    assert run["packages"]["numba"] and run["python"]
    if run["checkout"] is not None:  # from a git checkout (an installed wheel has none)
        assert re.fullmatch(r"[0-9a-f]{40}", run["checkout"]["commit"])


def test_resuming_on_other_software_is_recorded_and_said(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    evaluate(EXPERIMENT, tmp_path, plots_on=False, video=False)
    evaluate(EXPERIMENT, tmp_path, plots_on=False, video=False)  # nothing to run: no entry
    assert len(_environments(tmp_path)) == 1
    (tmp_path / "episodes" / "ORCA" / "00002.json").unlink()
    other = {**runner.environment_info(), "packages": {"numpy": "0.0"}}
    monkeypatch.setattr(runner, "environment_info", lambda: other)
    capsys.readouterr()
    evaluate(EXPERIMENT, tmp_path, plots_on=False, video=False)
    first, second = _environments(tmp_path)
    assert second == other and first["packages"]["numpy"] == np.__version__
    assert "other software" in capsys.readouterr().err
    (tmp_path / "environment.json").write_text("[1, 2]")
    (tmp_path / "episodes" / "ORCA" / "00002.json").unlink()
    with pytest.raises(ConfigError, match=r"corrupt .*environment\.json"):
        evaluate(EXPERIMENT, tmp_path, plots_on=False, video=False)


def test_adding_a_policy_reuses_the_finished_episodes(tmp_path: Path) -> None:
    first = Experiment(
        scenario="crossing",
        policies=(PolicySpec("goal_seek"),),
        episodes=2,
        duration_s=5.0,
        video_s=0.0,
    )
    evaluate(first, tmp_path, plots_on=False, video=False)
    kept = (tmp_path / "episodes" / "goal_seek" / "00000.json").read_text()
    more = Experiment(
        scenario="crossing",
        policies=(PolicySpec("goal_seek"), PolicySpec("random")),
        episodes=2,
        duration_s=5.0,
        video_s=0.0,
    )
    summary = evaluate(more, tmp_path, plots_on=False, video=False)
    assert set(summary) == {"goal_seek", "random"}
    assert (tmp_path / "episodes" / "goal_seek" / "00000.json").read_text() == kept
    changed = Experiment(
        scenario="crossing",
        policies=(PolicySpec("goal_seek", params={"slowdown_dist_m": 0.5}),),
        episodes=2,
        duration_s=5.0,
        video_s=0.0,
    )
    with pytest.raises(ConfigError, match="policy goal_seek"):
        evaluate(changed, tmp_path, plots_on=False, video=False)


def test_a_sweep_is_a_grid_of_whole_experiments_with_a_table_and_resumes(tmp_path: Path) -> None:
    from dataclasses import replace

    from corca_env.evaluation.runner import evaluate_sweep

    grid = replace(
        EXPERIMENT, episodes=1, sweep={"env.robot.drive": ["diff", "omni"], "seed": [0, 5]}
    )
    points = grid.points()
    assert [p for p, _ in points] == [
        {"env.robot.drive": d, "seed": s} for d in ("diff", "omni") for s in (0, 5)
    ]
    assert points[3][1].env == {"robot": {"drive": "omni"}} and points[3][1].seed == 5
    assert not points[0][1].sweep
    one = replace(EXPERIMENT, episodes=1, duration_s=3.0, sweep={"seed": [0, 1]})
    rows = evaluate_sweep(one, tmp_path / "s", plots_on=False)
    assert [(r["seed"], r["policy"]) for r in rows] == [
        (0, "ORCA"), (0, "goal_seek"), (1, "ORCA"), (1, "goal_seek"),
    ]  # fmt: skip
    assert "| seed | policy | success_rate" in (tmp_path / "s" / "sweep.md").read_text()
    episode = tmp_path / "s" / "points" / "seed=1" / "episodes" / "ORCA" / "00000.json"
    before = episode.read_text()
    assert evaluate_sweep(one, tmp_path / "s", plots_on=False) == rows  # resumed: nothing reruns
    assert episode.read_text() == before
    with pytest.raises(ConfigError, match=r"sweep\.policies"):
        replace(EXPERIMENT, sweep={"policies": [[]]})
    with pytest.raises(ConfigError, match=r"sweep\.seeds"):
        replace(EXPERIMENT, sweep={"seeds": [0]})
    with pytest.raises(ConfigError, match=r"sweep point \{'episodes': 0\}: episodes"):
        replace(EXPERIMENT, sweep={"episodes": [1, 0]}).points()
