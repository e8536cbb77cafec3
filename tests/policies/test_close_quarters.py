"""The close-quarters turn guard on hand-built cases: no turn sweeps into a neighbour's disc."""

import math

import numpy as np

from corca_env.policies.corca.close_quarters import box_distance, guard_turns, stopping_turn

FOOTPRINT = np.array([[-0.358, 0.268, -0.2525, 0.2525]])  # the P3-AT about its rotation centre
RATE, ACCEL, DT = math.radians(100.0), math.radians(90.0), 0.1


def guarded(
    action: tuple[float, float],
    rate: float,
    *neighbours: tuple[float, float],
    wanted: tuple[float, float] = (0.0, 0.7),
) -> list:
    """The guarded action of a robot at the origin heading +x that wants ``wanted`` (m/s)."""
    table = np.zeros((1, max(len(neighbours), 1), 5))
    for j, (x, y) in enumerate(neighbours):
        table[0, j] = (x, y, 0.0, 0.0, 0.438)
    return guard_turns(
        np.array([action]), np.array([wanted]), np.zeros(1), np.array([rate]),
        np.array([ACCEL]), np.array([0.7]), np.array([RATE]), table,
        np.array([len(neighbours)]), FOOTPRINT, DT,
    )[0].tolist()  # fmt: skip


def test_box_distance_is_to_the_nearest_side_or_corner_of_the_turned_box() -> None:
    assert box_distance(FOOTPRINT[0], 0.0, 0.0, 1.0) == 1.0 - 0.2525
    assert math.isclose(box_distance(FOOTPRINT[0], math.pi / 2, 0.0, 1.0), 1.0 - 0.268)
    assert math.isclose(box_distance(FOOTPRINT[0], 0.0, 0.568, 0.6525), math.hypot(0.3, 0.4))
    assert box_distance(FOOTPRINT[0], 0.0, 0.1, 0.1) == 0.0  # inside


def test_a_turn_sweeps_on_while_the_robot_brakes() -> None:
    reached = ACCEL * DT  # from rest, one step of the acceleration bound
    assert math.isclose(
        stopping_turn(0.0, RATE, ACCEL, DT), reached * DT + reached**2 / (2 * ACCEL)
    )
    full = stopping_turn(RATE, RATE, ACCEL, DT)
    assert math.isclose(full, RATE * DT + RATE**2 / (2 * ACCEL))  # 10 deg plus 56 deg braking
    assert stopping_turn(RATE, -RATE, ACCEL, DT) > 0.9  # cannot reverse: still turning left


def test_turns_are_free_without_neighbours_and_refused_when_they_sweep_in() -> None:
    assert guarded((0.0, 1.0), RATE) == [0.0, 1.0]
    left = (0.1, 0.75)  # beside the left side, 0.50 m from it, outside its 0.438 m disc
    assert guarded((0.0, 1.0), 0.0, left) == [0.0, 1.0]  # from rest the sweep stays outside
    assert guarded((0.0, 1.0), RATE, left) == [0.0, 0.0]  # at full rate it would sweep in
    assert guarded((0.0, -1.0), 0.0, left) == [0.0, -1.0]  # turning away is never refused


def test_a_refused_turn_becomes_a_move_along_the_own_axis() -> None:
    corner = (0.28, 0.6)  # already inside the disc at the front-left corner
    assert guarded((0.0, 1.0), 0.0, corner, wanted=(0.0, 0.7)) == [0.0, 0.0]  # square: stand
    back = guarded((0.0, 1.0), 0.0, corner, wanted=(-0.35, 0.35))  # away, behind the heading
    assert back == [-0.5, 0.0]
    on = guarded((0.5, 1.0), 0.0, corner, wanted=(0.35, 0.35))  # driving: on straight
    assert on == [0.5, 0.0]
