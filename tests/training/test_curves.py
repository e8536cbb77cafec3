"""Learning curves of one run or of curriculum stages, read back from TensorBoard."""

from pathlib import Path

import pytest

from corca_env.training.curves import main, read_stages


def _write_run(tb_dir: Path, points: list[tuple[int, float]]) -> Path:
    from torch.utils.tensorboard import SummaryWriter

    writer = SummaryWriter(str(tb_dir))
    for step, value in points:
        writer.add_scalar("rollout/ep_rew_mean", value, step)
    writer.close()
    return tb_dir


def test_stages_follow_one_another_on_one_step_axis(tmp_path: Path) -> None:
    first = _write_run(tmp_path / "stage0", [(100, 1.0), (200, 2.0)])
    second = _write_run(tmp_path / "stage1", [(50, 3.0), (100, 4.0)])
    scalars, starts = read_stages([first, second])
    assert scalars["rollout/ep_rew_mean"] == [(100, 1.0), (200, 2.0), (250, 3.0), (300, 4.0)]
    assert starts == [0, 200]


def test_the_command_writes_a_png_and_names_a_missing_folder(tmp_path: Path, capsys) -> None:
    run = _write_run(tmp_path / "run", [(10, 0.5), (20, 0.7)])
    out = tmp_path / "curve.png"
    assert main([str(run), str(run), "--out", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(SystemExit):
        main([str(tmp_path / "missing"), "--out", str(out)])
    assert "missing: no such TensorBoard folder" in capsys.readouterr().err
