"""Copies of a world taken while robots touch step exactly like the original."""

import copy
import pickle

import numpy as np
import pytest

import corca_env


def _drive_to_contact(seed: int) -> corca_env.CorcaParallelEnv:
    """Antipodal robots driven straight at their goals until two of them touch."""
    env = corca_env.parallel_env("antipodal_jittered")
    env.reset(seed=seed)
    for _ in range(200):
        batch = env.observation_batch()
        to_goal = batch.goals_world - batch.positions_world
        turn = np.arctan2(to_goal[:, 1], to_goal[:, 0]) - batch.headings_rad
        actions = np.column_stack(
            (np.ones(len(batch.agents)), np.clip(np.angle(np.exp(1j * turn)) / 0.5, -1, 1))
        )
        env.step_array(actions)
        if env.last_record.touching.any():
            return env
    raise AssertionError("no contact within 200 steps")


@pytest.mark.parametrize("how", ["pickle", "deepcopy"])
@pytest.mark.parametrize("seed", [0, 1])
def test_copy_right_after_contact_continues_identically(how: str, seed: int) -> None:
    env = _drive_to_contact(seed)
    twin = pickle.loads(pickle.dumps(env)) if how == "pickle" else copy.deepcopy(env)
    rng = np.random.default_rng(seed)
    touching_steps = 0
    for _ in range(120):
        actions = rng.uniform(-1, 1, (len(env.agents), 2))
        first, second = env.step_array(actions), twin.step_array(actions.copy())
        np.testing.assert_array_equal(first.observations, second.observations)
        np.testing.assert_array_equal(env.frame().poses, twin.frame().poses)
        np.testing.assert_array_equal(first.collided, second.collided)
        touching_steps += int(first.record.touching.any())
        if not env.agents:
            break
    assert touching_steps > 0
    assert env.episode_summary() == twin.episode_summary()


def test_a_copy_of_a_copy_taken_later_still_replays_every_step() -> None:
    env = _drive_to_contact(0)
    first = pickle.loads(pickle.dumps(env))  # flushes the open block of the original
    rng = np.random.default_rng(7)
    for _ in range(30):
        actions = rng.uniform(-1, 1, (len(env.agents), 2))
        env.step_array(actions)
        first.step_array(actions.copy())
    second = pickle.loads(pickle.dumps(env))  # must hold the steps before and after the first
    np.testing.assert_array_equal(second.frame().poses, env.frame().poses)
    np.testing.assert_array_equal(first.frame().poses, env.frame().poses)
