"""The shipped PPO models load, carry their training layout and drive a robot in an env."""

from pathlib import Path

import numpy as np
import pytest

import corca_env
from corca_env.training.policy import LAYOUT_ATTRIBUTE, Sb3Policy

MODELS = Path(__file__).resolve().parents[2] / "models"


@pytest.mark.parametrize("name", ["ppo_baseline", "ppo_sonar"])
def test_a_shipped_model_acts_on_the_env_it_was_trained_for(name: str) -> None:
    policy = Sb3Policy(MODELS / name / "model.zip")
    assert getattr(policy.model, LAYOUT_ATTRIBUTE)["neighbors"] == 4
    perception = "sonar" if name == "ppo_sonar" else "exact"
    env = corca_env.parallel_env("crossing", perception={"model": perception}, max_cycles=5)
    env.reset(seed=0)
    policy.reset()
    while env.agents:
        actions = {a: policy.act(env.robot_observation(a)) for a in env.agents}
        assert all(np.isfinite(v).all() and np.abs(v).max() <= 1.0 for v in actions.values())
        env.step(actions)
