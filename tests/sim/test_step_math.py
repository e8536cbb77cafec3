import numpy as np

from corca_env.sim.step_math import (
    FINISH_CODES,
    StepMasks,
    StepOutcome,
    clearance_deficit,
    goal_progress,
    passing_side,
    step_outcome,
)


def test_goal_progress_counts_only_robots_still_driving() -> None:
    poses = np.array([[0.0, 0.0, 0.0], [3.0, 4.0, 1.0], [1.0, 0.0, 0.0], [0.0, 0.1, 0.0]])
    goals = np.array([[0.0, 2.0], [0.0, 0.0], [1.0, 0.2], [0.0, 0.0]])
    previous = np.array([2.5, 6.0, 0.5, 1.0])
    parked = np.array([False, False, False, True])
    active = np.array([True, True, True, True])
    distances, progress, arrived, arrivals = goal_progress(
        poses, goals, previous, parked, active, 0.3
    )
    np.testing.assert_allclose(distances, [2.0, 5.0, 0.2, 0.1])
    np.testing.assert_allclose(progress, [0.5, 1.0, 0.3, 0.0])
    assert arrived.tolist() == [False, False, True, False]  # the parked robot does not re-arrive
    assert arrivals == 1
    _, progress, arrived, arrivals = goal_progress(poses, goals, previous, parked, ~active, 0.3)
    assert not progress.any() and not arrived.any() and arrivals == 0


WEIGHTS = np.array([1.0, 10.0, -20.0, -0.01, -0.05, 0.1, -0.5, -2.0])


def _outcome(finish: str, parked: list[bool], out_of_time: bool = False) -> StepOutcome:
    progress, arrived, contacts = [0.05, -0.02, 0.0], [True, True, False], [2, 1, 0]
    passing, clearance, touching = [0.5, 1.0, 0.0], [0.2, 0.0, 0.4], [True, True, False]
    halted, in_deadlock, in_group_stall = [True, False, True], [False, False, True], [True] * 3
    time = [1.0, 1.0, 1.0]
    unweighted = np.array(
        [progress, arrived, contacts, time, halted, passing, clearance, touching], dtype=float
    )
    return step_outcome(
        unweighted,
        WEIGHTS,
        StepMasks(
            np.array(arrived),
            np.array(halted),
            np.array(in_deadlock),
            np.array(in_group_stall),
            np.array([True, False, True]),
            np.array(parked),
        ),
        np.array(contacts),
        FINISH_CODES[finish],
        out_of_time,
    )


def test_step_outcome_weighs_each_term_and_zeroes_robots_that_did_not_act() -> None:
    terms, rewards, _, _, halted, in_deadlock, in_group_stall, collided, ended = _outcome(
        "roam", [False] * 3
    )
    np.testing.assert_allclose(terms[0], [0.05, 10.0, -40.0, -0.01, -0.05, 0.05, -0.1, -2.0])
    assert not terms[1].any() and rewards[1] == 0.0
    assert rewards[0] == sum(terms[0].tolist())  # in order, so a term at 0 changes no bit
    assert rewards[2] == -0.01 - 0.05 - 0.2
    assert halted.tolist() == [True, False, True]
    assert in_deadlock.tolist() == [False, False, True]
    assert in_group_stall.tolist() == [True, False, True]  # only robots that acted
    assert collided.tolist() == [True, False, False]
    assert not ended


def test_step_outcome_ends_episodes_by_finish_mode() -> None:
    waiting = _outcome("park", [True, True, False])  # park: all together, when all are
    assert not waiting.terminated.any() and not waiting.ended
    assert _outcome("park", [True] * 3).terminated.tolist() == [True, False, True]
    assert _outcome("remove", [True, True, False]).terminated.tolist() == [True, False, False]
    assert not _outcome("roam", [True] * 3).ended
    late = _outcome("remove", [True, True, False], out_of_time=True)
    assert late.terminated.tolist() == [True, False, False]
    assert late.truncated.tolist() == [False, False, True]  # never both, never for robots idle
    assert late.ended


def _passing(lateral_m: float, other_heading: float = np.pi, ahead_m: float = 0.6) -> float:
    """Robot 0 at the origin heading +x; robot 1 ``ahead_m`` ahead, ``lateral_m`` to its left."""
    poses = np.array([[0.0, 0.0, 0.0], [ahead_m, lateral_m, other_heading]])
    return float(passing_side(poses, np.array([True, True]), 2.0, 0.5)[0])


def test_passing_side_rewards_oncoming_robots_on_the_right_and_penalizes_the_left() -> None:
    assert _passing(-0.8) == 0.5  # full side (beyond the lane), half the range away
    assert _passing(0.8) == -0.5
    assert _passing(-0.25) == np.float64(0.5) * (1.0 - np.hypot(0.6, 0.25) / 2.0)
    assert _passing(0.0) == 0.0  # dead ahead: neither side
    assert _passing(0.8, other_heading=np.pi - 1.0) < 0.0  # facing within 60 deg of head-on


def test_passing_side_counts_only_facing_robots_ahead_and_in_range() -> None:
    assert _passing(0.5, other_heading=0.0) == 0.0  # same direction
    assert _passing(0.5, other_heading=np.pi / 2) == 0.0  # crossing, not oncoming
    assert _passing(0.5, ahead_m=-1.0) == 0.0  # behind
    assert _passing(-0.1, ahead_m=2.0) == 0.0  # out of range
    poses = np.array([[0.0, 0.0, 0.0], [1.0, 0.5, np.pi]])
    in_play = np.array([True, False])  # robot 1 parked or out of play: no term either way
    assert not passing_side(poses, in_play, 2.0, 0.5).any()


def test_passing_side_is_mirrored_so_both_robots_agree() -> None:
    poses = np.array([[0.0, 0.0, 0.0], [1.2, 0.5, np.pi]])  # each has the other on its left
    terms = passing_side(poses, np.array([True, True]), 2.0, 0.5)
    np.testing.assert_allclose(terms, [-0.35] * 2)


def test_clearance_deficit_grows_as_the_nearest_echo_comes_inside_the_clearance() -> None:
    sonar = np.full((4, 16), 5.0)
    sonar[0, 3] = 0.1  # one echo well inside 0.25 m
    sonar[1, 9] = 0.2
    sonar[2, :] = 0.25  # exactly at the clearance: nothing
    sonar[3, 0] = 0.05  # parked (not in play): nothing
    in_play = np.array([True, True, True, False])
    terms = clearance_deficit(sonar, in_play, 0.25)
    np.testing.assert_allclose(terms, [0.6, 0.2, 0.0, 0.0])
    assert not clearance_deficit(np.full((2, 16), 5.0), np.ones(2, dtype=bool), 0.25).any()
