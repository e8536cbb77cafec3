import gymnasium as gym
import numpy as np
from gymnasium.utils.env_checker import check_env

import corca_env
from corca_env.envs.single_agent import SingleAgentEnv


def test_registered_view_passes_check_env():
    env = gym.make("corca/crossing-single-v0", others="goal_seek", max_cycles=30)
    assert env.spec is not None and env.spec.id == "corca/crossing-single-v0"
    check_env(env.unwrapped)
    env.close()


def test_episode_ends_with_the_summary_and_others_are_separate_policies():
    env = corca_env.gym_env("crossing", learner="robot_2", others="orca", max_cycles=25)
    assert isinstance(env, SingleAgentEnv) and len(env.others) == 7
    assert len({id(p) for p in env._policies.values()}) == 7
    obs, _ = env.reset(seed=3)
    assert env.observation_space.contains(obs)
    steps, done, info = 0, False, {}
    while not done:
        obs, reward, terminated, truncated, info = env.step(np.array([0.3, 0.0], np.float32))
        assert isinstance(reward, float)
        steps, done = steps + 1, terminated or truncated
    assert steps == 25 and truncated and not terminated
    assert info["episode_summary"]["duration_s"] > 0 and "episode" not in info
    env.close()


def test_same_seed_same_episode():
    def run() -> list[np.ndarray]:
        env = corca_env.gym_env("antipodal_jittered", others="orca", max_cycles=10)
        trace = [env.reset(seed=11)[0]]
        trace += [env.step(np.array([1.0, 0.2]))[0] for _ in range(10)]
        return trace

    for a, b in zip(run(), run(), strict=True):
        np.testing.assert_array_equal(a, b)


def test_plain_sb3_trains_on_the_single_agent_view():
    from stable_baselines3 import PPO

    env = gym.make("corca/antipodal-single-v0", others="goal_seek", max_cycles=20)
    model = PPO("MlpPolicy", env, n_steps=32, batch_size=32, n_epochs=1, seed=0, device="cpu")
    model.learn(64)
    action, _ = model.predict(env.reset(seed=0)[0], deterministic=True)
    assert env.action_space.shape == action.shape
