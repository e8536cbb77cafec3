import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
import torch
import yaml

import corca_env
from corca_env.evaluation import EpisodeTask, run_episode

ROOT = Path(corca_env.__file__).resolve().parent.parent
TINY = [
    "--scenario", "random_arena", "--total-timesteps", "512", "--n-envs", "2", "--no-progress",
    "--set", "ppo.n_steps=16", "--set", "ppo.batch_size=128", "--set", "ppo.n_epochs=1",
    "--set", "checkpoint_every=256", "--set", "eval.every_steps=256",
    "--set", "eval.episodes=1", "--set", "eval.duration_s=2.0",
    "--set", "eval.scenarios=[crossing]",
]  # fmt: skip


def _run(args: list[str]) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run(
        [sys.executable, str(ROOT / "train" / "train_ppo.py"), *args],
        capture_output=True, text=True, timeout=120, env=env, cwd=ROOT,
    )  # fmt: skip


@pytest.mark.slow
def test_train_script_saves_resumes_and_the_model_evaluates(tmp_path: Path):
    run = tmp_path / "run"
    done = _run([*TINY, "--out", str(run)])
    assert done.returncode == 0, done.stderr
    assert "agent-steps/s" in done.stdout
    for name in ("config.yaml", "env_config.yaml", "command.txt", "model.zip", "timing.json"):
        assert (run / name).is_file(), name
    timing = json.loads((run / "timing.json").read_text())
    assert timing["agent_steps"] >= 512 and 0 < timing["env_share"] < 1
    assert yaml.safe_load((run / "config.yaml").read_text())["observation"]["neighbors"] == 4
    assert list((run / "tb").rglob("events.out.tfevents.*"))
    checkpoint = sorted((run / "checkpoints").glob("*.zip"))[0]
    resumed = _run(["--resume", str(checkpoint), "--total-timesteps", "768", "--no-progress"])
    assert resumed.returncode == 0, resumed.stderr
    assert json.loads((run / "timing.json").read_text())["agent_steps"] == 768 - 256
    task = EpisodeTask("crossing", f"sb3:{run / 'model.zip'}", {}, "sb3", 0, 1, {"max_cycles": 15})
    result = run_episode(task)
    assert result["steps"] == 15 and 0.0 <= result["success_rate"] <= 1.0


def _weights(run: Path) -> dict[str, Any]:
    from stable_baselines3 import PPO

    return PPO.load(run / "model.zip", device="cpu").policy.state_dict()


@pytest.mark.slow
def test_periodic_evaluation_does_not_change_the_trained_weights(tmp_path: Path):
    from corca_env.training.train import main

    assert main([*TINY, "--out", str(tmp_path / "with_eval")]) == 0
    assert main([*TINY, "--set", "eval.every_steps=0", "--out", str(tmp_path / "without")]) == 0
    with_eval, without = _weights(tmp_path / "with_eval"), _weights(tmp_path / "without")
    assert all(torch.equal(with_eval[k], without[k]) for k in with_eval)
