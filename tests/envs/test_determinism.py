from typing import Any

import numpy as np

import corca_env


def _rollout(seed: int, steps: int = 500) -> list[tuple[Any, ...]]:
    env = corca_env.parallel_env(
        "antipodal_jittered",
        sonar={"noise_std_m": 0.02, "dropout_prob": 0.05},
        perception={"position_noise_std_m": 0.01},
        observation={"neighbors": 2},
        finish_mode="roam",
    )
    observations, _ = env.reset(seed=seed)
    action_rng = np.random.default_rng(1234)
    trace: list[tuple[Any, ...]] = [tuple(observations[a].tobytes() for a in env.agents)]
    for _ in range(steps):
        actions = {a: action_rng.uniform(-1, 1, 2) for a in env.agents}
        observations, rewards, terms, truncs, infos = env.step(actions)
        trace.append(
            (
                tuple(observations[a].tobytes() for a in sorted(observations)),
                tuple(rewards[a] for a in sorted(rewards)),
                tuple(repr(infos[a]) for a in sorted(infos)),
                tuple(terms.values()),
                tuple(truncs.values()),
            )
        )
        if not env.agents:
            break
    return trace


def test_same_seed_same_trajectory_bit_for_bit() -> None:
    first, second = _rollout(7), _rollout(7)
    assert len(first) == 501
    assert first == second


def test_different_seeds_differ() -> None:
    assert _rollout(7, steps=20) != _rollout(8, steps=20)


def test_reset_without_seed_continues_the_stream() -> None:
    env = corca_env.parallel_env("random_arena")
    first, _ = env.reset(seed=5)
    second, _ = env.reset()
    assert not np.array_equal(first["robot_0"], second["robot_0"])
    again, _ = env.reset(seed=5)
    np.testing.assert_array_equal(first["robot_0"], again["robot_0"])
