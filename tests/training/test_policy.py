from pathlib import Path

import numpy as np
import pytest
from stable_baselines3 import PPO

from corca_env.envs.factory import parallel_env
from corca_env.evaluation import EpisodeTask, run_episode
from corca_env.policies.base import Policy
from corca_env.policies.registry import POLICY_NAMES, make_policy
from corca_env.training.copies import EnvSpec
from corca_env.training.policy import LAYOUT_ATTRIBUTE, Sb3Policy, encode_frame, layout
from corca_env.training.vec_env import CorcaVecEnv

NEIGHBORS = {"observation": {"neighbors": 3}}


@pytest.fixture(scope="module")
def model_path(tmp_path_factory: pytest.TempPathFactory) -> Path:
    venv = CorcaVecEnv([EnvSpec("crossing", NEIGHBORS)])
    model = PPO("MlpPolicy", venv, n_steps=8, batch_size=64, seed=0, device="cpu")
    setattr(model, LAYOUT_ATTRIBUTE, layout(venv.env_method("__getattribute__", "config")[0]))
    path = tmp_path_factory.mktemp("model") / "model.zip"
    model.save(path)
    venv.close()
    return path


def test_registry_builds_sb3_policies_that_share_one_model(model_path: Path):
    assert "sb3:PATH" in POLICY_NAMES
    first, second = make_policy(f"sb3:{model_path}"), make_policy(f"sb3:{model_path}")
    assert isinstance(first, Sb3Policy) and isinstance(first, Policy)
    assert first is not second and first.model is second.model
    with pytest.raises(ValueError, match="no model file"):
        make_policy("sb3:/nonexistent/model.zip")


def test_acts_deterministically_on_the_flat_observation(model_path: Path):
    env = parallel_env("crossing", **NEIGHBORS)
    env.reset(seed=0)
    policy = make_policy(f"sb3:{model_path}")
    policy.reset(seed=1)
    observation = env.robot_observation("robot_3")
    action = policy.act(observation)
    assert action.shape == (2,) and np.all(np.abs(action) <= 1)
    np.testing.assert_array_equal(action, policy.act(observation))
    assert isinstance(policy, Sb3Policy)
    expected, _ = policy.model.predict(observation.flat, deterministic=True)
    np.testing.assert_allclose(action, np.clip(expected, -1, 1))


def test_re_encodes_when_the_env_flat_vector_has_another_layout(model_path: Path):
    rich = parallel_env("crossing", **NEIGHBORS)
    plain = parallel_env("crossing")
    rich.reset(seed=4)
    plain.reset(seed=4)
    for _ in range(5):
        rich.step(dict.fromkeys(rich.agents, np.array([0.5, 0.1])))
        plain.step(dict.fromkeys(plain.agents, np.array([0.5, 0.1])))
    observation = plain.robot_observation("robot_1")
    assert observation.flat is not None and observation.flat.size == 22
    np.testing.assert_allclose(
        encode_frame(observation, rich.config), rich.robot_observation("robot_1").flat, atol=1e-6
    )
    policy = make_policy(f"sb3:{model_path}")
    with_flat = policy.act(rich.robot_observation("robot_1"))
    np.testing.assert_allclose(policy.act(observation), with_flat, atol=1e-5)


def test_run_episode_with_an_sb3_policy(model_path: Path):
    task = EpisodeTask("crossing", f"sb3:{model_path}", {}, "sb3", 0, 0, env={"max_cycles": 20})
    result = run_episode(task)
    assert result["steps"] == 20 and result["policy"] == "sb3"
