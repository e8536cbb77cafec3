"""RLlib PPO with one shared module: train a couple of iterations, save, score via corca eval.

Marked ``rllib``: these need the rllib extra (``ray[rllib]``, which pins gymnasium), so the
README's test command deselects them and .ci/run runs them in a second venv with
``python -m pytest -q -m rllib tests/rllib``.
"""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.rllib

TRAIN = [
    "--scenario", "crossing", "--total-timesteps", "2048", "--seed", "3",
    "--set", "ppo.n_steps=128", "--set", "ppo.batch_size=256", "--set", "ppo.n_epochs=2",
    "--set", "env.duration_s=6.0", "--set", "observation.frame_stack=2", "--no-progress",
]  # fmt: skip


def _corca(*args: str) -> subprocess.CompletedProcess[str]:
    command = [sys.executable, "-m", "corca_env.cli", *args]
    result = subprocess.run(command, capture_output=True, text=True, timeout=600, check=False)
    assert result.returncode == 0, result.stderr[-3000:]
    return result


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One tiny training run of ``corca train --trainer rllib`` (two iterations)."""
    out = tmp_path_factory.mktemp("rllib") / "run"
    result = _corca("train", "--trainer", "rllib", *TRAIN, "--out", str(out))
    assert "agent-steps/s" in result.stdout and "rllib:" in result.stdout
    return out


def test_training_writes_a_checkpoint_and_its_timing(run: Path) -> None:
    timing = json.loads((run / "timing.json").read_text())
    assert timing["trainer"] == "rllib" and timing["agent_steps"] >= 2048
    assert timing["agent_steps_per_s"] > 0
    facts = json.loads((run / "checkpoint" / "corca_layout.json").read_text())
    assert facts["module"] == "shared" and facts["layout"]["frame_stack"] == 2
    assert (run / "checkpoint" / "rllib_checkpoint.json").is_file()
    lines = (run / "progress.jsonl").read_text().splitlines()
    assert [json.loads(line)["iteration"] for line in lines] == [1, 2]


def test_corca_eval_scores_the_checkpoint_on_every_metric(run: Path, tmp_path: Path) -> None:
    policy = f"rllib:{run / 'checkpoint'}"
    out = tmp_path / "eval"
    _corca(
        "eval", "--scenario", "crossing", "--policy", f"{policy},goal_seek", "--episodes", "2",
        "--duration-s", "5", "--no-video", "--no-plots", "--out", str(out),
    )  # fmt: skip
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary) == {policy, "goal_seek"}
    assert set(summary[policy]) == set(summary["goal_seek"])  # the same metrics as any policy
    assert summary[policy]["simulations"] == 2
    again = tmp_path / "again"
    _corca(
        "eval", "--scenario", "crossing", "--policy", policy, "--episodes", "2",
        "--duration-s", "5", "--no-video", "--no-plots", "--out", str(again), "--workers", "2",
    )  # fmt: skip
    second = json.loads((again / "summary.json").read_text())[policy]
    first = {k: v for k, v in summary[policy].items() if k != "wall_time_s"}
    assert first == {k: v for k, v in second.items() if k != "wall_time_s"}  # deterministic


def test_the_policy_acts_like_the_module_on_stacked_frames(run: Path) -> None:
    import torch

    import corca_env
    from corca_env.training.rllib_policy import RllibPolicy

    env = corca_env.parallel_env("crossing", duration_s=3.0)  # one frame, not the trained two
    env.reset(seed=0)
    policy = RllibPolicy(run / "checkpoint")
    policy.reset(seed=0)
    batch = env.observation_batch()
    observation = batch.row(0)
    action = policy.act(observation)
    assert action.shape == (2,) and np.all(np.abs(action) <= 1.0)
    assert observation.flat is not None
    stacked = np.asarray(policy._features._frames, dtype=np.float32)
    assert stacked.size == 2 * observation.flat.size
    out = policy.module.forward_inference({"obs": torch.from_numpy(stacked)[None, :]})
    mean = out["action_dist_inputs"][0, :2].detach().numpy()
    np.testing.assert_allclose(action, np.clip(mean, -1.0, 1.0), rtol=1e-6)


def test_one_shared_module_over_rllibs_own_pettingzoo_wrapper() -> None:
    from ray.rllib.env.wrappers.pettingzoo_env import ParallelPettingZooEnv

    from corca_env.config import configs_dir
    from corca_env.training import rllib
    from corca_env.training.config import load_train_config

    config = load_train_config(
        configs_dir() / "train" / "ppo.yaml", "crossing", {"n_envs": 2, "ppo": {"n_steps": 64}}
    )
    ppo = rllib.ppo_config(config)
    assert set(ppo.policies) == {"shared"}
    assert {rllib.shared_module(f"robot_{i}") for i in range(8)} == {"shared"}
    assert ppo.train_batch_size_per_learner == 64 * 8 * 2  # n_steps x robots x copies
    assert ppo.minibatch_size == config.ppo.batch_size and ppo.num_epochs == config.ppo.n_epochs
    assert ppo.num_env_runners == 2
    env = rllib.make_env(ppo.env_config)
    assert isinstance(env, ParallelPettingZooEnv)
    assert sorted(env.possible_agents) == [f"robot_{i}" for i in range(8)]
