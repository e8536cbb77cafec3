import pytest

import corca_env.training
from corca_env import cli


def test_corca_train_forwards_every_argument(monkeypatch: pytest.MonkeyPatch):
    seen: list[list[str]] = []
    monkeypatch.setattr(corca_env.training, "main", lambda argv: seen.append(list(argv)) or 0)
    argv = ["--scenario", "crossing", "--no-progress", "--set", "ppo.n_steps=8", "--seed", "1"]
    assert cli.main(["train", *argv]) == 0
    assert cli.main(["train", "--help"]) == 0
    assert seen == [argv, ["--help"]]
