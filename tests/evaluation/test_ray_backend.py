"""``corca eval --backend ray``: the same report as the process pool, resumable, clear errors.

Ray is in the test extra, so these run wherever the README's test command runs. Each Ray run
starts a local Ray (4-7 s), so the experiment is small.
"""

import contextlib
import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from corca_env import cli
from corca_env.evaluation import runner

EXPERIMENT = """\
name: tiny
scenario: antipodal_jittered
policies:
  - {name: orca, label: ORCA}
  - {name: goal_seek}
episodes: 3
duration_s: 30.0
video_s: 0.0
"""
# 300 steps an episode: long enough that the resume test can kill the run between episodes
# (at 6 s a whole episode took about as long as its poll of the output folder).
WALL_KEYS = {"wall_time_s"}


def _experiment(tmp_path: Path) -> Path:
    path = tmp_path / "tiny.yaml"
    path.write_text(EXPERIMENT)
    return path


def _eval(experiment: Path, out: Path, *flags: str) -> list[str]:
    return [
        sys.executable, "-m", "corca_env.cli", "eval", "--experiment", str(experiment),
        "--no-plots", "--out", str(out), *flags,
    ]  # fmt: skip


def _run(command: list[str]) -> subprocess.CompletedProcess[str]:
    result = subprocess.run(command, capture_output=True, text=True, timeout=300, check=False)
    assert result.returncode == 0, result.stderr
    return result


def _summary(out: Path) -> dict:
    summary = json.loads((out / "summary.json").read_text())
    return {p: {k: v for k, v in s.items() if k not in WALL_KEYS} for p, s in summary.items()}


def _episodes(out: Path) -> list[dict]:
    rows = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
    return [{k: v for k, v in row.items() if k not in WALL_KEYS} for row in rows]


@pytest.fixture(scope="module")
def process_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The reference: the default backend with two worker processes."""
    folder = tmp_path_factory.mktemp("process")
    out = folder / "out"
    _run(_eval(_experiment(folder), out, "--workers", "2"))
    return out


def test_ray_backend_writes_the_process_backends_report(tmp_path: Path, process_run: Path) -> None:
    out = tmp_path / "ray"
    result = _run(_eval(_experiment(tmp_path), out, "--backend", "ray"))
    assert _summary(out) == _summary(process_run)
    assert _episodes(out) == _episodes(process_run)
    assert (out / "table.md").read_text() == (process_run / "table.md").read_text()
    assert sorted(p.name for p in out.iterdir()) == sorted(p.name for p in process_run.iterdir())
    assert "episodes: 100%" in result.stderr  # the progress bar
    assert not (out / runner.LOCK_NAME).exists()


def test_a_killed_ray_run_resumes_to_the_same_summary(tmp_path: Path, process_run: Path) -> None:
    out = tmp_path / "ray"
    command = _eval(_experiment(tmp_path), out, "--backend", "ray", "--workers", "1")
    # Its own session, so that the kill takes the run and the local Ray it started together.
    process = subprocess.Popen(
        command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    deadline = time.monotonic() + 240
    while len(list(out.glob("episodes/*/*.json"))) < 2 and time.monotonic() < deadline:
        assert process.poll() is None, "the run ended before it could be killed"
        time.sleep(0.01)
    os.killpg(process.pid, signal.SIGKILL)
    process.wait(timeout=60)
    finished = len(list(out.glob("episodes/*/*.json")))
    assert 2 <= finished < 6, finished
    assert (out / runner.LOCK_NAME).exists()  # left by the killed run, taken as stale
    assert not (out / "summary.json").exists()
    _run(command)
    assert _summary(out) == _summary(process_run)
    assert _episodes(out) == _episodes(process_run)
    assert not list(out.rglob("*.tmp"))


@pytest.fixture
def cluster(tmp_path: Path) -> Iterator[tuple[str, dict[str, str]]]:
    """A one-node Ray cluster on loopback (``ray start --head``): its address and client env."""
    port = _free_port()
    temp = tempfile.mkdtemp(prefix="ray", dir="/tmp")  # short: Ray's socket paths must fit
    env = {
        **os.environ,
        "RAY_AUTH_MODE": "token",  # Ray's default for clusters; a token of this test's own
        "RAY_AUTH_TOKEN": secrets.token_hex(32),
        "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER": "0",  # bind the loopback interface only
        "RAY_USAGE_STATS_ENABLED": "0",
    }
    head = subprocess.Popen(
        [str(Path(sys.executable).with_name("ray")), "start", "--head", "--block",
         f"--port={port}", "--num-cpus=2", "--include-dashboard=false",
         "--disable-usage-stats", f"--temp-dir={temp}"],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            assert head.poll() is None, "ray start --head failed"
            with socket.socket() as probe:
                if probe.connect_ex(("127.0.0.1", port)) == 0:
                    break
            time.sleep(0.2)
        yield f"127.0.0.1:{port}", env
    finally:
        # The whole session at once: SIGTERM would drain the node for 30 s first.
        with contextlib.suppress(ProcessLookupError):
            os.killpg(head.pid, signal.SIGKILL)
        head.wait(timeout=30)
        shutil.rmtree(temp, ignore_errors=True)


def test_a_cluster_address_gives_the_same_report(
    tmp_path: Path, process_run: Path, cluster: tuple[str, dict[str, str]]
) -> None:
    address, env = cluster
    out = tmp_path / "cluster"
    command = _eval(_experiment(tmp_path), out, "--backend", "ray", "--address", address)
    result = subprocess.run(command, env=env, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert _summary(out) == _summary(process_run)
    assert _episodes(out) == _episodes(process_run)


def _one_line(capsys: pytest.CaptureFixture[str]) -> str:
    err = capsys.readouterr().err.strip()
    assert "Traceback" not in err
    assert len(err.splitlines()) == 1, err
    return err


def test_ray_not_installed_is_one_line_naming_the_extra(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` now raises ImportError
    out = tmp_path / "run"
    code = cli.main(["eval", "--scenario", "crossing", "--backend", "ray", "--out", str(out)])
    assert code == 2
    err = _one_line(capsys)
    assert "pip install 'corca-env[ray]'" in err and "not installed" in err
    assert not out.exists()  # refused before any lock or episode


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def test_an_unreachable_address_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    address = f"127.0.0.1:{_free_port()}"  # nothing listens there
    started = time.monotonic()
    code = cli.main(
        ["eval", "--scenario", "crossing", "--episodes", "1", "--backend", "ray",
         "--address", address, "--no-video", "--no-plots", "--out", str(tmp_path / "run")]
    )  # fmt: skip
    assert code == 2
    err = _one_line(capsys)
    assert f"--address {address}: no Ray cluster answers there" in err and "ray start" in err
    assert time.monotonic() - started < 30
    assert not (tmp_path / "run" / runner.LOCK_NAME).exists()


def test_an_address_without_the_ray_backend_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = cli.main(
        ["eval", "--scenario", "crossing", "--address", "auto", "--out", str(tmp_path / "run")]
    )
    assert code == 2
    assert "add --backend ray" in _one_line(capsys)


def test_ctrl_c_stops_a_ray_run_in_one_line_and_keeps_its_episodes(tmp_path: Path) -> None:
    out = tmp_path / "ray"
    command = _eval(_experiment(tmp_path), out, "--backend", "ray", "--workers", "1")
    process = subprocess.Popen(  # Ctrl-C as in a terminal, also when pytest runs with it ignored
        command, stderr=subprocess.PIPE, text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )  # fmt: skip
    deadline = time.monotonic() + 240
    while not list(out.glob("episodes/*/*.json")) and time.monotonic() < deadline:
        time.sleep(0.05)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    assert "Traceback" not in err and "finished episodes" in err and "resumes" in err
    assert list(out.glob("episodes/*/*.json")) and not (out / runner.LOCK_NAME).exists()
