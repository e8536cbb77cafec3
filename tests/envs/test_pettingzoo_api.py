import pickle
import types

import numpy as np
import pytest
from pettingzoo.test import (
    max_cycles_test,
    parallel_api_test,
    performance_benchmark,
    render_test,
)
from pettingzoo.utils import parallel_to_aec

import corca_env
from corca_env.scenarios import scenario_names


@pytest.mark.parametrize("scenario", scenario_names())
def test_parallel_api(scenario: str) -> None:
    parallel_api_test(corca_env.parallel_env(scenario), num_cycles=1000)


def test_parallel_api_remove_mode_and_neighbour_observation() -> None:
    env = corca_env.parallel_env(
        "antipodal_jittered", finish_mode="remove", observation={"neighbors": 3, "frame_stack": 2}
    )
    parallel_api_test(env, num_cycles=1000)


def test_render_through_aec() -> None:
    def env_fn(render_mode: str | None = None) -> object:
        return parallel_to_aec(corca_env.parallel_env("crossing", render_mode=render_mode))

    render_test(env_fn)


def test_max_cycles_through_aec() -> None:
    module = types.SimpleNamespace(
        parallel_env=lambda **kw: corca_env.parallel_env("crossing", **kw),
        env=lambda **kw: corca_env.env("crossing", **kw),
    )
    max_cycles_test(module)


def test_performance_benchmark_through_aec(capsys: pytest.CaptureFixture[str]) -> None:
    performance_benchmark(corca_env.env("random_arena"))
    assert "turns per second" in capsys.readouterr().out


def test_spaces_are_cached_and_identical() -> None:
    env = corca_env.parallel_env("crossing")
    assert env.observation_space("robot_0") is env.observation_space("robot_7")
    assert env.action_space("robot_0") is env.action_space("robot_3")
    assert env.metadata["name"] == "corca_crossing_v0"


def test_pickle_round_trip_continues_identically() -> None:
    env = corca_env.parallel_env("crossing", sonar={"noise_std_m": 0.01})
    env.reset(seed=3)
    action = {a: np.array([0.6, 0.2], dtype=np.float32) for a in env.agents}
    for _ in range(20):
        env.step(action)
    clone = pickle.loads(pickle.dumps(env))
    for _ in range(30):
        obs_a, rew_a, *_ = env.step(action)
        obs_b, rew_b, *_ = clone.step(action)
    for agent in obs_a:
        np.testing.assert_array_equal(obs_a[agent], obs_b[agent])
        assert rew_a[agent] == rew_b[agent]


def test_make_by_registered_id() -> None:
    assert "corca/roaming-v0" in corca_env.env_ids()
    env = corca_env.make("corca/doorway-v0")
    assert env.metadata["name"] == "corca_doorway_v0"
    with pytest.raises(ValueError, match="unknown env id"):
        corca_env.make("corca/nowhere-v0")


def test_pickle_after_rendering() -> None:
    env = corca_env.parallel_env("crossing", render_mode="rgb_array")
    env.reset(seed=0)
    assert env.render().shape[2] == 3
    clone = pickle.loads(pickle.dumps(env))
    assert clone.render().shape == env.render().shape


def test_metadata_name_follows_an_explicit_config() -> None:
    config = corca_env.resolve_config("doorway")
    assert corca_env.parallel_env(config=config).metadata["name"] == "corca_doorway_v0"
