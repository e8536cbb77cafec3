import numpy as np

from corca_env.envs.step_math import FINISH_CODES, goal_progress, step_outcome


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


WEIGHTS = np.array([1.0, 10.0, -20.0, -0.01, -0.05])


def _outcome(finish: str, parked: list[bool], out_of_time: bool = False) -> tuple[np.ndarray, ...]:
    return step_outcome(
        np.array([0.05, -0.02, 0.0]),
        np.array([True, True, False]),
        np.array([2, 1, 0]),
        np.array([True, False, True]),
        np.array([False, False, True]),
        np.array([True, False, True]),
        np.array(parked),
        WEIGHTS,
        FINISH_CODES[finish],
        out_of_time,
    )


def test_step_outcome_weighs_each_term_and_zeroes_robots_that_did_not_act() -> None:
    terms, rewards, _, _, halted, in_deadlock, collided = _outcome("roam", [False] * 3)
    np.testing.assert_allclose(terms[0], [0.05, 10.0, -40.0, -0.01, -0.05])
    assert not terms[1].any() and rewards[1] == 0.0
    assert rewards[0] == terms[0].sum() and rewards[2] == -0.01 - 0.05
    assert halted.tolist() == [True, False, True]
    assert in_deadlock.tolist() == [False, False, True]
    assert collided.tolist() == [True, False, False]


def test_step_outcome_ends_episodes_by_finish_mode() -> None:
    assert not _outcome("park", [True, True, False])[2].any()  # park: all together, when all are
    assert _outcome("park", [True] * 3)[2].tolist() == [True, False, True]
    assert _outcome("remove", [True, True, False])[2].tolist() == [True, False, False]
    assert not _outcome("roam", [True] * 3)[2].any()
    _, _, terminated, truncated, *_ = _outcome("remove", [True, True, False], out_of_time=True)
    assert terminated.tolist() == [True, False, False]
    assert truncated.tolist() == [False, False, True]  # never both, never for robots not acting
