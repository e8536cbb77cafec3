"""What a new user meets at the ``corca`` command: help, errors, Ctrl-C, the run lock, notices."""

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from corca_env import cli, kernel_cache
from corca_env.evaluation import runner

TINY = ["--scenario", "crossing", "--policy", "goal_seek", "--episodes", "2", "--duration-s", "2"]


def _eval(out: Path, *extra: str) -> list[str]:
    return ["eval", *TINY, "--no-video", "--no-plots", "--out", str(out), *extra]


def _error_line(capsys: pytest.CaptureFixture[str]) -> str:
    err = capsys.readouterr().err.strip()
    assert "Traceback" not in err
    assert len(err.splitlines()) == 1, err
    return err


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


def test_help_documents_every_flag_and_shows_defaults() -> None:
    parser = cli.build_parser()
    for name, sub in _subparsers(parser).items():
        for action in sub._actions:
            assert action.help, f"corca {name}: {action.dest} has no help"
    render = _subparsers(parser)["render"].format_help()
    assert "(default: crossing)" in render and "(default: runs/episode.mp4)" in render
    evaluate = _subparsers(parser)["eval"].format_help()
    assert "(default: process)" in evaluate  # --backend
    assert "default: 1 process" in evaluate  # --workers, whose default depends on --backend
    assert "(default: None)" not in evaluate and "(default: False)" not in evaluate


def test_version_comes_from_the_package(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["--version"])
    assert exit_info.value.code == 0
    assert capsys.readouterr().out.strip() == f"corca {cli.package_version()}"
    assert cli.package_version().count(".") >= 1


def test_eval_without_a_choice_refuses_instead_of_running_hours(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert cli.main(["eval", "--out", str(tmp_path / "run")]) == 2
    err = _error_line(capsys)
    assert "--scenario NAME" in err and "--experiment FILE" in err
    assert "crossing" in err and "roaming" in err  # the scenarios are listed
    assert not (tmp_path / "run").exists()


def test_a_misspelt_flag_gets_a_did_you_mean(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["eval", "--senario", "crossing", "--out", str(tmp_path)])
    assert exit_info.value.code == 2
    assert "did you mean --scenario?" in capsys.readouterr().err
    assert cli.flag_hint("--zzzzzz", cli.build_parser()) == ""


def test_bench_lists_the_valid_names(capsys: pytest.CaptureFixture[str]) -> None:
    assert "env_step" in cli.benchmark_names()
    assert cli.main(["bench", "env_stp"]) == 2
    err = _error_line(capsys)
    assert "did you mean 'env_step'?" in err and "scaling" in err
    assert cli.main(["bench"]) == 2
    assert "env_step" in _error_line(capsys)


@pytest.mark.parametrize(
    ("make", "expected"),
    [
        (lambda d: d / "missing.yaml", "no such file"),
        (lambda d: d, "is a folder"),
        (lambda d: (d / "notes.yaml").write_text("a: [b\n  c: d:\n") and d / "notes.yaml", "line"),
        (lambda d: (d / "list.yaml").write_text("- 1\n- 2\n") and d / "list.yaml", "mapping"),
    ],
)
def test_bad_experiment_files_are_one_line_errors(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], make: object, expected: str
) -> None:
    path = make(tmp_path)  # type: ignore[operator]
    assert cli.main(["eval", "--experiment", str(path), "--out", str(tmp_path / "o")]) == 2
    err = _error_line(capsys)
    assert expected in err and str(path) in err


def test_unknown_scenario_gets_a_did_you_mean(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert cli.main(["eval", "--scenario", "crosing", "--out", str(tmp_path)]) == 2
    assert "did you mean 'crossing'?" in _error_line(capsys)


def test_a_corrupt_episode_file_names_the_file_and_the_fix(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    assert cli.main(_eval(out)) == 0
    broken = out / "episodes" / "goal_seek" / "00001.json"
    broken.write_text('{"policy": "goal_seek", "epis')
    capsys.readouterr()
    assert cli.main(_eval(out)) == 2
    err = _error_line(capsys)
    assert str(broken) in err and "delete it to re-run that episode" in err
    broken.unlink()
    assert cli.main(_eval(out)) == 0  # the fix the message gives works
    assert json.loads(broken.read_text())["episode"] == 1


def test_ctrl_c_keeps_the_results_and_the_same_command_resumes(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    calls: list[int] = []
    real = runner.run_episode

    def interrupted(task: runner.EpisodeTask) -> dict:
        calls.append(task.index)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(task)

    out = tmp_path / "run"
    monkeypatch.setattr(runner, "run_episode", interrupted)
    assert cli.main(_eval(out)) == 130
    err = capsys.readouterr().err
    assert "interrupted; the 1 finished episodes" in err and "same command again resumes" in err
    kept = out / "episodes" / "goal_seek" / "00000.json"
    before = kept.read_text()
    assert not (out / runner.LOCK_NAME).exists()  # the lock goes with the run
    monkeypatch.setattr(runner, "run_episode", real)
    assert cli.main(_eval(out)) == 0
    assert kept.read_text() == before
    assert len(list((out / "episodes").glob("*/*.json"))) == 2


def test_a_second_eval_into_a_busy_folder_refuses(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    out.mkdir()
    lock = out / runner.LOCK_NAME
    holder = os.getppid()  # a live process other than this one
    lock.write_text(f"{holder}\n")
    assert cli.main(_eval(out)) == 2
    err = _error_line(capsys)
    assert str(lock) in err and f"PID {holder}" in err
    assert not (out / "config.yaml").exists()  # it did none of the work
    assert lock.read_text() == f"{holder}\n"


def test_a_stale_lock_of_a_dead_process_is_taken_over(tmp_path: Path) -> None:
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    out = tmp_path / "run"
    out.mkdir()
    (out / runner.LOCK_NAME).write_text(f"{dead.pid}\n")
    assert cli.main(_eval(out)) == 0
    assert (out / "summary.json").exists() and not (out / runner.LOCK_NAME).exists()


def test_notices_cover_the_plots_and_the_video(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    assert cli.main(["eval", *TINY, "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "writing the plots" in err and "rendering the example video" in err
    assert err.index("writing the plots") < err.index("rendering the example video")
    assert (out / "halts.png").exists() and (out / "episode.mp4").exists()


def test_kernel_cache_detection(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "cache"))
    root = tmp_path / "pkg"
    (root / "sub").mkdir(parents=True)
    (root / "sub" / "kernels.py").write_text("x = 1\n")
    assert not cli.kernels_cached(root)
    folder = kernel_cache.directory(root) / "sub_0123"
    folder.mkdir(parents=True)
    (folder / "kernels.fast-3.py311.nbi").write_bytes(b"")
    assert cli.kernels_cached(root)
    (root / "sub" / "kernels.py").write_text("x = 2\n")  # an edited source: another folder
    assert not cli.kernels_cached(root)


def test_the_compile_notice_is_printed_when_nothing_is_cached(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(cli, "kernels_cached", lambda: False)
    cli._compile_notice()
    err = capsys.readouterr().err
    assert "compiling" in err and "once" in err
    monkeypatch.setattr(cli, "kernels_cached", lambda: True)
    cli._compile_notice()
    assert capsys.readouterr().err == ""


def test_sigint_with_workers_exits_130_with_one_line(tmp_path: Path) -> None:
    out = tmp_path / "run"
    command = [
        sys.executable, "-m", "corca_env.cli", "eval", "--scenario", "antipodal_jittered",
        "--policy", "goal_seek", "--episodes", "40", "--duration-s", "20", "--workers", "2",
        "--no-video", "--no-plots", "--out", str(out),
    ]  # fmt: skip
    process = subprocess.Popen(  # Ctrl-C as in a terminal, also when pytest runs with it ignored
        command, stderr=subprocess.PIPE, text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )  # fmt: skip
    deadline = time.monotonic() + 240
    while not list(out.glob("episodes/*/*.json")) and time.monotonic() < deadline:
        time.sleep(0.1)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    assert "Traceback" not in err  # the workers leave Ctrl-C to the parent
    assert "finished episodes" in err and "resumes" in err
    assert list(out.glob("episodes/*/*.json")) and not (out / runner.LOCK_NAME).exists()


def test_a_corrupt_config_file_is_a_one_line_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    assert cli.main(_eval(out)) == 0
    (out / "config.yaml").write_text("experiment: [unclosed\n")
    capsys.readouterr()
    assert cli.main(_eval(out)) == 2
    err = _error_line(capsys)
    assert str(out / "config.yaml") in err and "new --out folder" in err
