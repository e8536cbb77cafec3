"""The close-quarters guards on hand-built cases: no turn sweeps in, no drive outruns braking."""

import math

import numpy as np

from corca_env.policies.corca.params import RuleThresholds
from corca_env.policies.corca.rules.base import constants
from corca_env.policies.corca.rules.close_quarters import (
    Motion,
    box_distance,
    echo_obstacles,
    free_travel,
    guard_brakes,
    guard_turns,
    stopping_turn,
)
from corca_env.sensors.sonar import MOUNT_POSES_BODY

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
    motion = Motion(
        np.zeros(1), np.array([rate]), np.array([0.5]), np.array([ACCEL]), np.array([0.7]),
        np.array([RATE]), FOOTPRINT,
    )  # fmt: skip
    return guard_turns(
        np.array([action]), np.array([wanted]), motion, table, np.array([len(neighbours)]), DT
    )[0].tolist()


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


def braked(
    speed_mps: float, *neighbours: tuple[float, float], velocity: tuple[float, float] = (0.0, 0.0)
) -> float:
    """The brake guard's speed (m/s) for a robot at the origin heading +x, wanting ``speed``.

    Every neighbour moves at ``velocity`` (world frame, m/s).
    """
    table = np.zeros((1, max(len(neighbours), 1), 5))
    for j, (x, y) in enumerate(neighbours):
        table[0, j] = (x, y, *velocity, 0.438)
    action = np.array([[speed_mps / 0.7, 0.3]])
    motion = Motion(
        np.zeros(1), np.zeros(1), np.array([0.5]), np.array([ACCEL]), np.array([0.7]),
        np.array([RATE]), FOOTPRINT,
    )  # fmt: skip
    out = guard_brakes(action, motion, table, np.array([len(neighbours)]), DT)[0]
    assert out[1] == 0.3  # the turn command is left alone
    return float(out[0] * 0.7)


def travel(heading: float, sign: float, neighbours: np.ndarray) -> float:
    """:func:`free_travel` of the P3-AT footprint, 0.5 m/s^2 braking assumed for neighbours."""
    return float(free_travel(FOOTPRINT[0], heading, sign, neighbours, len(neighbours), 0.5, DT))


def test_free_travel_is_to_the_first_disc_in_the_boxes_way() -> None:
    front, back = FOOTPRINT[0, 1], -FOOTPRINT[0, 0]
    one = np.array([[1.5, 0.0, 0.0, 0.0, 0.438]])
    assert math.isclose(travel(0.0, 1.0, one), 1.5 - front - 0.438)
    assert travel(0.0, -1.0, one) == math.inf  # it lies ahead, not behind
    assert math.isclose(travel(math.pi, -1.0, one), 1.5 - back - 0.438)
    offset = np.array([[1.5, 0.5, 0.0, 0.0, 0.438]])  # 0.2475 beyond the box's side
    reach = math.sqrt(0.438**2 - (0.5 - 0.2525) ** 2)
    assert math.isclose(travel(0.0, 1.0, offset), 1.5 - front - reach)
    clear = np.array([[1.5, 0.7, 0.0, 0.0, 0.438], [0.0, 0.5, 0.0, 0.0, 0.438]])
    assert travel(0.0, 1.0, clear) == math.inf  # passes; beside: no nearer


def test_the_brake_guard_caps_a_drive_at_what_stops_short_of_the_disc() -> None:
    assert braked(0.7) == 0.7  # nobody near
    assert braked(0.7, (3.0, 0.0)) == 0.7  # far enough to stop from full speed
    free = 1.2 - FOOTPRINT[0, 1] - 0.438
    cap = braked(0.7, (1.2, 0.0))
    assert cap < 0.7 and math.isclose(cap * DT + cap**2 / (2 * 0.5), free)
    assert braked(-0.5, (1.2, 0.0)) == -0.5  # backing away from it is not capped
    assert braked(0.7, (0.5, 0.0)) == 0.0  # already at the disc: stand


def test_free_travel_leaves_room_for_an_oncoming_neighbour_to_stop() -> None:
    front = FOOTPRINT[0, 1]
    oncoming = np.array([[1.5, 0.0, -0.6, 0.2, 0.438]])  # 0.6 m/s towards the robot, drifting
    stop = 0.6 * DT + 0.6**2 / (2 * 0.5)  # one step at 0.6 m/s, then braking at 0.5 m/s^2
    free = travel(0.0, 1.0, oncoming)
    assert math.isclose(free, 1.5 - front - 0.438 - stop)
    leaving = np.array([[1.5, 0.0, 0.6, 0.0, 0.438]])  # moving away: no more room than static
    assert math.isclose(travel(0.0, 1.0, leaving), 1.5 - front - 0.438)


def test_the_brake_guard_stops_short_of_an_oncoming_robot_that_brakes_too() -> None:
    assert braked(0.7, (1.6, 0.0)) == 0.7  # standing there, it leaves room to stop from 0.7
    oncoming = braked(0.7, (1.6, 0.0), velocity=(-0.6, 0.0))
    stop = 0.6 * DT + 0.6**2 / (2 * 0.5)
    free = 1.6 - FOOTPRINT[0, 1] - 0.438 - stop
    assert oncoming < 0.7 and math.isclose(oncoming * DT + oncoming**2 / (2 * 0.5), free)
    assert braked(0.7, (1.6, 0.0), velocity=(-0.7, 0.0)) < oncoming


def echo_table(ranges: np.ndarray, walls: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`echo_obstacles` of one robot at (1, 2) heading +y with one perceived neighbour."""
    neighbours = np.zeros((1, 3, 5))
    neighbours[0, 0] = (0.0, 2.0, 0.0, 0.0, 0.438)  # 2 m ahead
    return echo_obstacles(
        neighbours, np.array([1]), ranges[None, :], MOUNT_POSES_BODY, np.array([[1.0, 2.0]]),
        np.array([math.pi / 2]), walls, constants(RuleThresholds()),
    )  # fmt: skip


def echo_point(transducer: int, range_m: float) -> tuple[float, float]:
    """Where that transducer's echo lies relative to the robot of :func:`echo_table`."""
    x, y, heading = MOUNT_POSES_BODY[transducer]
    body = (x + range_m * math.cos(heading), y + range_m * math.sin(heading))
    return -body[1], body[0]  # heading +y turns body x into world y


def test_unexplained_echoes_follow_the_perceived_neighbours_as_standing_discs() -> None:
    ranges = np.full(16, 5.0)
    ranges[3] = 1.0  # the 10 degree transducer, left of the nose: nothing perceived there
    table, counts = echo_table(ranges, np.zeros((0, 4)))
    assert counts.tolist() == [2] and table.shape == (1, 19, 5)  # the 5 m readings: too far
    assert table[0, 0].tolist() == [0.0, 2.0, 0.0, 0.0, 0.438]  # the neighbour first
    ex, ey = echo_point(3, 1.0)
    assert np.allclose(table[0, 1], (ex, ey, 0.0, 0.0, RuleThresholds().echo_margin_m))


def test_echoes_off_a_known_wall_or_a_perceived_neighbour_add_nothing() -> None:
    ranges = np.full(16, 5.0)
    ranges[3] = 1.0
    ex, ey = echo_point(3, 1.0)
    wall = np.array([[ex, ey + 2.05, ex + 2.0, ey + 2.05]])  # 5 cm from the echo, in the world
    assert echo_table(ranges, wall)[1].tolist() == [1]  # only the neighbour
    ranges[3] = 1.6  # now the echo lies in the perceived neighbour's disc, 0.35 m from it
    assert echo_table(ranges, np.zeros((0, 4)))[1].tolist() == [1]


def test_the_echo_brake_guard_stops_short_of_what_the_sonar_sees_but_perception_misses() -> None:
    ranges = np.full((1, 16), 5.0)
    ranges[0, 3:5] = 0.6  # both nose transducers echo 0.6 m ahead; no neighbour is perceived
    table, counts = echo_obstacles(
        np.zeros((1, 1, 5)), np.array([0]), ranges, MOUNT_POSES_BODY, np.zeros((1, 2)),
        np.zeros(1), np.zeros((0, 4)), constants(RuleThresholds()),
    )  # fmt: skip
    motion = Motion(
        np.zeros(1), np.zeros(1), np.array([0.5]), np.array([ACCEL]), np.array([0.7]),
        np.array([RATE]), FOOTPRINT,
    )  # fmt: skip
    action = np.array([[1.0, 0.0]])
    blind = guard_brakes(action, motion, np.zeros((1, 1, 5)), np.array([0]), DT)
    assert blind.tolist() == [[1.0, 0.0]]  # the perceived neighbours alone: full speed
    capped = guard_brakes(action, motion, table, counts, DT)[0, 0] * 0.7
    nose = MOUNT_POSES_BODY[3, 0] + 0.6 * math.cos(MOUNT_POSES_BODY[3, 2])
    free = nose - FOOTPRINT[0, 1] - RuleThresholds().echo_margin_m  # the echo's disc, head-on
    assert 0.0 < capped < 0.7
    assert math.isclose(capped * DT + capped**2 / (2 * 0.5), free)
