import numpy as np
import pytest
from stable_baselines3.common.vec_env import VecEnv

from corca_env.envs.factory import parallel_env
from corca_env.training.copies import EnvSpec
from corca_env.training.vec_env import CorcaVecEnv


def _rollout(venv: CorcaVecEnv, steps: int, seed: int) -> list[tuple]:
    venv.seed(seed)
    trace = [(venv.reset().copy(),)]
    rng = np.random.default_rng(1)
    for _ in range(steps):
        obs, rewards, dones, infos = venv.step(rng.uniform(-1, 1, (venv.num_envs, 2)))
        terminal = [i["terminal_observation"] for i in infos if "terminal_observation" in i]
        trace.append((obs.copy(), rewards.copy(), dones.copy(), terminal))
    return trace


def _assert_same(a: list[tuple], b: list[tuple]) -> None:
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        for u, v in zip(x, y, strict=True):
            np.testing.assert_array_equal(np.asarray(u), np.asarray(v))


def test_slots_are_copies_times_robots_and_shapes_match():
    specs = [EnvSpec("crossing"), EnvSpec("random_arena", {"observation": {"neighbors": 0}})]
    venv = CorcaVecEnv(specs)
    assert isinstance(venv, VecEnv)
    assert venv.num_envs == 16 and venv.num_copies == 2
    assert venv.seed(5)[:9] == [5] * 8 + [6]
    obs = venv.reset()
    assert obs.shape == (16, *venv.observation_space.shape) and obs.dtype == np.float32
    obs, rewards, dones, infos = venv.step(np.zeros((16, 2), dtype=np.float32))
    assert obs.shape == (16, 22) and rewards.shape == (16,) and dones.shape == (16,)
    assert len(infos) == 16 and set(infos[0]) >= {"reward_terms", "TimeLimit.truncated"}
    assert venv.get_attr("num_robots") == [8] * 16
    venv.set_attr("label", "a")
    venv.set_attr("label", "b", indices=[8])
    assert venv.get_attr("label", indices=[0, 7, 8]) == ["a", "a", "b"]
    assert venv.env_method("episode_summary", indices=3)[0]["duration_s"] == pytest.approx(0.1)
    assert venv.env_is_wrapped(object) == [False] * 16  # type: ignore[arg-type]
    assert venv.env_time_s > 0
    venv.close()


def test_truncation_is_time_limit_and_auto_resets_with_terminal_observation():
    venv = CorcaVecEnv([EnvSpec("crossing", {"max_cycles": 3})])
    venv.seed(0)
    venv.reset()
    zeros = np.zeros((8, 2), dtype=np.float32)
    for _ in range(2):
        _, _, dones, _ = venv.step(zeros)
        assert not dones.any()
    obs, _, dones, infos = venv.step(zeros)
    assert dones.all()
    assert all(i["TimeLimit.truncated"] for i in infos)
    assert all(i["episode"]["l"] == 3 and "episode_summary" in i for i in infos)
    terminal = np.stack([i["terminal_observation"] for i in infos])
    reference = parallel_env("crossing", max_cycles=3)
    reference.reset(seed=0)
    for _ in range(3):
        last, *_ = reference.step(dict.fromkeys(reference.agents, np.zeros(2)))
    np.testing.assert_array_equal(terminal, np.stack(list(last.values())))
    fresh, _ = reference.reset()
    np.testing.assert_array_equal(obs, np.stack(list(fresh.values())))
    venv.close()


def test_termination_is_not_truncation():
    venv = CorcaVecEnv([EnvSpec("crossing", {"goal_tolerance_m": 100.0})])
    venv.reset()
    _, _, dones, infos = venv.step(np.zeros((8, 2), dtype=np.float32))
    assert dones.all()
    assert not any(i["TimeLimit.truncated"] for i in infos)
    assert all(i["is_success"] and "terminal_observation" in i for i in infos)
    venv.close()


def test_same_seed_same_rollout_and_other_seed_differs():
    specs = [EnvSpec("random_arena", {"max_cycles": 15}), EnvSpec("crossing", {"max_cycles": 15})]
    first, second, other = (CorcaVecEnv(specs) for _ in range(3))
    a, b, c = _rollout(first, 40, 3), _rollout(second, 40, 3), _rollout(other, 40, 4)
    _assert_same(a, b)
    assert not np.array_equal(a[0][0], c[0][0])
    for venv in (first, second, other):
        venv.close()


def test_subprocess_mode_equals_in_process():
    specs = [EnvSpec("random_arena", {"max_cycles": 12}), EnvSpec("crossing", {"max_cycles": 12})]
    local = CorcaVecEnv(specs)
    remote = CorcaVecEnv(specs, subprocess=True)
    try:
        _assert_same(_rollout(local, 30, 7), _rollout(remote, 30, 7))
        assert remote.get_attr("num_robots", indices=[15]) == [8]
    finally:
        local.close()
        remote.close()


def test_remove_mode_keeps_finished_slots_valid_until_the_copy_resets():
    probe = parallel_env("random_arena")
    probe.reset(seed=2)
    distances = np.linalg.norm(probe.spec.waypoints[:, 0] - probe.spec.starts[:, :2], axis=1)
    tolerance = float(np.median(distances))
    env = {"finish_mode": "remove", "goal_tolerance_m": tolerance, "max_cycles": 4}
    venv = CorcaVecEnv([EnvSpec("random_arena", env)])
    venv.seed(2)
    venv.reset()
    zeros = np.zeros((8, 2), dtype=np.float32)
    _, rewards, dones, infos = venv.step(zeros)
    near = distances <= tolerance
    assert 0 < near.sum() < 8
    np.testing.assert_array_equal(dones, near)
    assert all(not infos[i]["TimeLimit.truncated"] for i in np.flatnonzero(near))
    for _ in range(2):
        obs, rewards, dones, infos = venv.step(zeros)
        assert not dones.any()
        assert np.all(obs[near] == 0) and np.all(rewards[near] == 0)
    _, _, dones, infos = venv.step(zeros)
    assert dones.all()
    for i in np.flatnonzero(near):
        assert infos[i]["filler"] and not infos[i]["TimeLimit.truncated"]
        assert np.all(infos[i]["terminal_observation"] == 0)
    assert all(infos[i]["TimeLimit.truncated"] for i in np.flatnonzero(~near))
    venv.close()


def test_roam_mode_never_terminates_and_has_no_success_flag():
    venv = CorcaVecEnv([EnvSpec("roaming", {"max_cycles": 2})])
    venv.reset()
    venv.step(np.zeros((8, 2), dtype=np.float32))
    _, _, dones, infos = venv.step(np.zeros((8, 2), dtype=np.float32))
    assert dones.all() and all(i["TimeLimit.truncated"] and "is_success" not in i for i in infos)
    venv.close()
