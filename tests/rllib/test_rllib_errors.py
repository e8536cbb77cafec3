"""The RLlib paths fail in one line where the extra or the checkpoint is missing (no RLlib)."""

import sys
from pathlib import Path

import pytest

from corca_env import cli


def _one_line(capsys: pytest.CaptureFixture[str]) -> str:
    err = capsys.readouterr().err.strip()
    assert "Traceback" not in err
    assert len(err.splitlines()) == 1, err
    return err


def test_rllib_not_installed_is_one_line_naming_the_extra(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, "ray.rllib", None)  # `import ray.rllib...` raises ImportError
    code = cli.main(["train", "--trainer", "rllib", "--out", str(tmp_path / "run")])
    assert code == 2
    assert "pip install 'corca-env[rllib]'" in _one_line(capsys)
    assert not (tmp_path / "run").exists()


def test_a_missing_checkpoint_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    missing = tmp_path / "nowhere"
    code = cli.main(
        ["eval", "--scenario", "crossing", "--policy", f"rllib:{missing}", "--out",
         str(tmp_path / "run")]
    )  # fmt: skip
    assert code == 2
    err = _one_line(capsys)
    assert f"rllib policy: no checkpoint of corca train --trainer rllib at '{missing}'" in err


def test_rllib_is_a_registered_prefix() -> None:
    from corca_env.policies.registry import POLICY_NAMES

    assert "rllib:PATH" in POLICY_NAMES and "sb3:PATH" in POLICY_NAMES
