import numpy as np
import pytest

import corca_env


def test_step_before_reset_is_a_runtime_error() -> None:
    env = corca_env.gym_env("crossing", others="goal_seek")
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(np.zeros(2))


def test_step_after_the_end_is_a_runtime_error() -> None:
    env = corca_env.gym_env("crossing", others="goal_seek", max_cycles=2)
    env.reset(seed=0)
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(np.zeros(2))
        done = terminated or truncated
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(np.zeros(2))
