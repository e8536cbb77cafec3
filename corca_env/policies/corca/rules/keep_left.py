"""Keep left: in a corridor, drive in the lane on the left of the direction of travel.

The lane comes from the known walls near the robot: across its direction of travel it measures
the free width (:func:`~.base.free_distance` to the left and to the right, up to
``lane_width_max_m``; wider is open space, where there is no lane). The lane's centre lies a
quarter of that width from the left wall (the middle of the left half), but never closer to it
than the own ORCA radius, and never beyond the middle. There is a lane only where two fit (the
own ORCA disc and an oncoming robot's, each its radius from its left wall, a combined radius
apart: 2.16 m for two P3-ATs on ``diff``; narrower, the robots pass in single file or not at
all; with no robot coming, one like oneself stands in for it) and where the corridor goes on
``lane_ahead_m`` ahead, so that the lanes end before a junction or the mouth of a corridor,
where the crossing rules decide. The lane is kept whether or not a robot is coming
(``lane_range_m`` 0, the default), so a group is in file before it meets the other; oncoming
robots keep to their left, so the two directions pass in separate lanes; a robot that still
has to merge left waits for the one in its lane beside it (:func:`merge_speed`), and in a
corridor an overtake target with no room to pass on either side is followed, not overtaken
(:func:`~.overtaking.overtake_side`). The lane fades out over the last ``2 * lane_lookahead_m``
to the goal, so it ends at the goal itself.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from corca_env.policies.corca.rules.base import (
    HEAD_ON,
    SAME_DIRECTION,
    Neighborhood,
    RuleConstants,
    RuleState,
    free_distance,
    unit,
)


@njit(cache=True)
def renew_lane(state: RuleState, i: int, position: np.ndarray, goal: np.ndarray) -> None:
    """Start robot ``i``'s lane where it is when it has none or its goal has changed."""
    s = state
    if not s.has_lane[i] or s.lane_goals[i, 0] != goal[0] or s.lane_goals[i, 1] != goal[1]:
        s.lane_starts[i, 0], s.lane_starts[i, 1] = position[0], position[1]
        s.lane_goals[i, 0], s.lane_goals[i, 1] = goal[0], goal[1]
        s.has_lane[i] = True


@njit(cache=True)
def lane_velocity(
    position: np.ndarray,
    lane_start: np.ndarray,
    goal: np.ndarray,
    offset_m: float,
    lookahead_m: float,
    speed: float,
) -> np.ndarray:
    """Preferred velocity pursuing a lane ``offset_m`` left of the line ``lane_start -> goal``.

    The target is ``lookahead_m`` ahead along the line, shifted left by the offset; the offset
    fades linearly over the last ``2 * lookahead_m`` so the lane ends at the goal itself.
    """
    length = math.hypot(goal[0] - lane_start[0], goal[1] - lane_start[1])
    if length == 0.0 or speed == 0.0:
        return unit(goal - position) * speed
    ax, ay = (goal[0] - lane_start[0]) / length, (goal[1] - lane_start[1]) / length
    s = (position[0] - lane_start[0]) * ax + (position[1] - lane_start[1]) * ay + lookahead_m
    if s >= length:
        return unit(goal - position) * speed
    shift = offset_m * min(1.0, (length - s) / (2.0 * lookahead_m))
    target = np.array([lane_start[0] + ax * s - ay * shift, lane_start[1] + ay * s + ax * shift])
    return unit(target - position) * speed


@njit(cache=True)
def stand_in_combined(nb: Neighborhood) -> float:
    """Combined radius of an oncoming robot like oneself: own ORCA radius plus own disc."""
    return nb.radius + nb.body_radius


@njit(cache=True)
def oncoming_combined(nb: Neighborhood, c: RuleConstants) -> float:
    """The combined radius the lane check reserves for an oncoming robot (0: no lane now).

    With ``lane_range_m`` 0 (the default: a lane in every corridor) a robot like oneself stands
    in for it, the own ORCA radius plus the own disc as the other sees it; otherwise the largest
    combined radius of a robot coming head-on closer than ``lane_range_m``.
    """
    if c.lane_range_m <= 0.0:
        return stand_in_combined(nb)
    largest = 0.0
    for j in range(nb.rel_pos.shape[0]):
        near = math.hypot(nb.rel_pos[j, 0], nb.rel_pos[j, 1]) < c.lane_range_m
        if nb.rel[j, HEAD_ON] and near:
            largest = max(largest, nb.combined[j])
    return largest


@njit(cache=True)
def free_sides(
    point: np.ndarray, direction: np.ndarray, walls: np.ndarray, reach: float
) -> tuple[float, float]:
    """Free distance from ``point`` to the walls on the left and on the right of ``direction``."""
    left = np.array([-direction[1], direction[0]])
    return free_distance(point, left, walls, reach), free_distance(point, -left, walls, reach)


@njit(cache=True)
def free_across(nb: Neighborhood, walls: np.ndarray, c: RuleConstants) -> tuple[float, float]:
    """Free distance to the walls on the left and the right of travel, up to the lane maximum.

    Computed once per robot and step; the corridor test, the lane and the overtaking rule's
    "two lanes fit" all read it.
    """
    return free_sides(nb.position, nb.direction, walls, c.lane_width_max_m)


@njit(cache=True)
def lane_shift(
    nb: Neighborhood, sides: tuple[float, float], c: RuleConstants, need: float
) -> float:
    """How far left (negative: right) of the robot its lane's centre lies; 0 without a lane.

    There is a lane where the free width across the direction of travel is below
    ``lane_width_max_m`` (wider is open space) and at least ``need``, the width two lanes take.

    Args:
        nb: The robot's view (position, direction of travel, ORCA radius).
        sides: :func:`free_across` of this view.
        c: Rule thresholds (``lane_width_max_m``).
        need: Least free width with a lane.
    """
    reach = c.lane_width_max_m
    to_left, to_right = sides
    width = to_left + to_right
    if to_left >= reach or to_right >= reach or width >= reach or width < need:
        return 0.0
    wanted = min(max(0.25 * width, nb.radius), 0.5 * width)
    return to_left - wanted


@njit(cache=True)
def lanes_fit(nb: Neighborhood, sides: tuple[float, float], c: RuleConstants) -> bool:
    """Whether two lanes fit across the direction of travel here (:func:`keep_left`'s width).

    The width :func:`lane_shift` needs for two lanes with a robot like oneself oncoming, below
    ``lane_width_max_m``; ``sides`` is :func:`free_across` of this view.
    """
    width = sides[0] + sides[1]
    return 2.0 * nb.radius + stand_in_combined(nb) <= width < c.lane_width_max_m


@njit(cache=True)
def corridor_ahead(nb: Neighborhood, walls: np.ndarray, c: RuleConstants) -> bool:
    """Whether the corridor goes on ``lane_ahead_m`` ahead (free width below the lane maximum).

    The point ahead is taken only as far as the walls let the robot see along its direction of
    travel; ``lane_ahead_m`` 0 always answers yes.
    """
    if c.lane_ahead_m <= 0.0:
        return True
    d = nb.direction
    ahead = free_distance(nb.position, d, walls, c.lane_ahead_m)
    point = np.array([nb.position[0] + d[0] * ahead, nb.position[1] + d[1] * ahead])
    to_left, to_right = free_sides(point, d, walls, c.lane_width_max_m)
    return to_left + to_right < c.lane_width_max_m


@njit(cache=True)
def in_corridor(
    nb: Neighborhood, sides: tuple[float, float], walls: np.ndarray, c: RuleConstants
) -> bool:
    """Whether the robot is in a corridor: narrower than ``lane_width_max_m`` here and ahead.

    ``sides`` is :func:`free_across` of this view (here); ``walls`` the known segments (ahead).
    """
    return sides[0] + sides[1] < c.lane_width_max_m and corridor_ahead(nb, walls, c)


@njit(cache=True)
def keep_left(
    nb: Neighborhood,
    pref: np.ndarray,
    goal: np.ndarray,
    sides: tuple[float, float],
    corridor: bool,
    c: RuleConstants,
) -> np.ndarray:
    """``pref`` steered into the lane on the left of travel (see :func:`oncoming_combined`).

    The target is ``lane_lookahead_m`` ahead, shifted by :func:`lane_shift` (faded out over the
    last ``2 * lane_lookahead_m`` to the goal); the speed stays ``|pref|``. ``sides`` is
    :func:`free_across` of this view and ``corridor`` its :func:`in_corridor` (the caller's,
    which the follow rule reads too).
    """
    speed = math.hypot(pref[0], pref[1])
    oncoming = oncoming_combined(nb, c)
    if speed == 0.0 or oncoming == 0.0 or not corridor:
        return pref
    # two lanes: each robot its ORCA radius (the other's taken as the own) from its left wall,
    # and the two a combined radius apart
    shift = lane_shift(nb, sides, c, 2.0 * nb.radius + oncoming)
    if shift == 0.0:
        return pref
    to_goal = math.hypot(goal[0] - nb.position[0], goal[1] - nb.position[1])
    shift *= min(1.0, to_goal / (2.0 * c.lane_lookahead_m))
    d, look = nb.direction, c.lane_lookahead_m
    if shift > 0.0:
        follow = merge_speed(nb, c)
        if follow < speed:
            return d * follow
    return unit(np.array([d[0] * look - d[1] * shift, d[1] * look + d[0] * shift])) * speed


@njit(cache=True)
def merge_speed(nb: Neighborhood, c: RuleConstants) -> float:
    """Speed along the own direction at which a robot merging left falls in behind (else inf).

    A robot that still has to move left into its lane gives way to every robot moving the same
    way on its left that is not yet a combined radius ahead of it, nor half of one behind: it
    waits (speed 0) until the robot has pulled ahead, then merges in behind (a zip: who is
    ahead goes first; waiting, not creeping, lets the lane form before oncoming robots
    arrive). Only the robot on the right gives way (the pair's views are mirror images), so two
    robots abreast never both wait.
    """
    ex, ey = nb.direction[0], nb.direction[1]
    for j in range(nb.rel_pos.shape[0]):
        if not nb.rel[j, SAME_DIRECTION]:
            continue
        px, py = nb.rel_pos[j, 0], nb.rel_pos[j, 1]
        along = px * ex + py * ey
        lateral = -px * ey + py * ex
        if lateral <= 0.0 or along >= nb.combined[j] or along <= -0.5 * nb.combined[j]:
            continue
        if lateral >= nb.combined[j] + c.overtake_clearance_m:
            continue
        return 0.0
    return np.inf
