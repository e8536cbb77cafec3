import numpy as np

from corca_env.envs.step_math import goal_progress, reward_terms


def test_goal_progress_counts_only_robots_still_driving() -> None:
    poses = np.array([[0.0, 0.0, 0.0], [3.0, 4.0, 1.0], [1.0, 0.0, 0.0], [0.0, 0.1, 0.0]])
    goals = np.array([[0.0, 2.0], [0.0, 0.0], [1.0, 0.2], [0.0, 0.0]])
    previous = np.array([2.5, 6.0, 0.5, 1.0])
    parked = np.array([False, False, False, True])
    active = np.array([True, True, True, True])
    distances, progress, arrived = goal_progress(poses, goals, previous, parked, active, 0.3)
    np.testing.assert_allclose(distances, [2.0, 5.0, 0.2, 0.1])
    np.testing.assert_allclose(progress, [0.5, 1.0, 0.3, 0.0])
    assert arrived.tolist() == [False, False, True, False]  # the parked robot does not re-arrive
    _, progress, arrived = goal_progress(poses, goals, previous, parked, ~active, 0.3)
    assert not progress.any() and not arrived.any()


def test_reward_terms_weigh_each_term_and_zero_robots_that_did_not_act() -> None:
    weights = np.array([1.0, 10.0, -20.0, -0.01, -0.05])
    terms, rewards = reward_terms(
        np.array([0.05, -0.02]),
        np.array([True, True]),
        np.array([2, 1]),
        np.array([True, False]),
        np.array([True, False]),
        weights,
    )
    np.testing.assert_allclose(terms[0], [0.05, 10.0, -40.0, -0.01, -0.05])
    assert not terms[1].any() and rewards[1] == 0.0
    assert rewards[0] == terms[0].sum()
