"""The C-ORCA traffic rules as compiled functions of one robot's own view of its neighbours.

Everything here is computed by robot ``i`` from its :class:`~corca_env.data_types.RobotObservation`
alone. For neighbour ``j``: ``rel_pos = p_j - p_i``, ``rel_vel = v_i - v_j`` and the *direction of
travel* ``e`` is the unit preferred velocity towards the goal (the heading when there is none).
A *bearing* is the angle of ``rel_pos`` from ``e``, counter-clockwise positive (left > 0).

Definitions (thresholds in :class:`~corca_env.policies.corca.params.RuleThresholds`):

* **conflict**: ``rel_vel`` lies inside the truncated velocity obstacle of the pair, i.e. at the
  present velocities the two ORCA discs touch within the time horizon (or already overlap). The
  test is point-symmetric, so both robots of a pair reach the same answer from their own views.
* **standing**: speed below ``moving_mps``. **same direction**: moving, velocity within
  ``same_direction_deg`` of ``e``. **head-on**: moving, velocity within ``head_on_deg`` of ``-e``.
* **ahead**: in front of the line through oneself across the direction of travel;
  **behind**: bearing within ``behind_deg`` of 180 deg.
* **on the right**: bearing in ``[-right_max_deg, -right_min_deg]`` and neither same direction nor
  head-on (a crossing robot, the case the right-priority rule is about).
* **overtake target**: ahead, same direction or standing, ``slower_mps`` below the own preferred
  speed along ``e``, closer than ``overtake_range_m`` and laterally within the combined radius
  plus ``overtake_clearance_m``. **overtaker**: behind, same direction, ``slower_mps`` faster
  along ``e`` than oneself, taken as the faster of the own speed along ``e`` and the own
  preferred speed (a robot held up by a third one is not overtaken by its peers queueing behind
  it), closer than ``overtake_range_m``.

The functions take the thresholds as :class:`RuleConstants` (angles as radians and cosines),
made once by :func:`constants`, so that the per-step team kernel and the tests call the very same
compiled code.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from corca_env.policies.corca.params import RuleSwitches, RuleThresholds

RECIPROCAL_SHARE = 0.5
"""ORCA's reciprocal share of the avoidance (RVO2), the floor of every C-ORCA share."""

CONFLICT, STANDING, SAME_DIRECTION, HEAD_ON, BEHIND, ON_RIGHT = range(6)
"""Columns of the ``(k, 6)`` boolean table :func:`relations` returns, one row per neighbour."""


class RuleConstants(NamedTuple):
    """:class:`RuleThresholds` in the form the compiled rules use (see :func:`constants`)."""

    yield_share: float
    cos_same_direction: float
    cos_head_on: float
    right_min_rad: float
    right_max_rad: float
    moving_mps: float
    slower_mps: float
    behind_min_rad: float
    overtake_range_m: float
    overtake_clearance_m: float
    overtake_angle_rad: float
    lane_offset_m: float
    lane_lookahead_m: float
    lane_range_m: float
    left_turn_rad: float
    block_speed_mps: float
    block_range_m: float
    block_time_s: float
    yield_time_s: float
    yield_speed_mps: float
    compass_deadband_m: float
    squeeze_speed_mps: float
    squeeze_time_s: float
    robot_clearance_m: float


class RuleFlags(NamedTuple):
    """:class:`RuleSwitches` as a tuple the compiled kernels accept."""

    right_priority: bool
    keep_left: bool
    overtaking: bool
    left_turn: bool
    deadlock_recovery: bool
    squeeze: bool
    turn_guard: bool
    brake_guard: bool


def constants(th: RuleThresholds) -> RuleConstants:
    """The compiled rules' form of ``th``: degrees become radians or cosines."""
    return RuleConstants(
        yield_share=th.yield_share,
        cos_same_direction=math.cos(math.radians(th.same_direction_deg)),
        cos_head_on=math.cos(math.radians(th.head_on_deg)),
        right_min_rad=math.radians(th.right_min_deg),
        right_max_rad=math.radians(th.right_max_deg),
        moving_mps=th.moving_mps,
        slower_mps=th.slower_mps,
        behind_min_rad=math.pi - math.radians(th.behind_deg),
        overtake_range_m=th.overtake_range_m,
        overtake_clearance_m=th.overtake_clearance_m,
        overtake_angle_rad=math.radians(th.overtake_angle_deg),
        lane_offset_m=th.lane_offset_m,
        lane_lookahead_m=th.lane_lookahead_m,
        lane_range_m=th.lane_range_m,
        left_turn_rad=math.radians(th.left_turn_deg),
        block_speed_mps=th.block_speed_mps,
        block_range_m=th.block_range_m,
        block_time_s=th.block_time_s,
        yield_time_s=th.yield_time_s,
        yield_speed_mps=th.yield_speed_mps,
        compass_deadband_m=th.compass_deadband_m,
        squeeze_speed_mps=th.squeeze_speed_mps,
        squeeze_time_s=th.squeeze_time_s,
        robot_clearance_m=th.robot_clearance_m,
    )


def flags(switches: RuleSwitches) -> RuleFlags:
    """The compiled kernels' form of ``switches``."""
    return RuleFlags(
        right_priority=switches.right_priority,
        keep_left=switches.keep_left,
        overtaking=switches.overtaking,
        left_turn=switches.left_turn,
        deadlock_recovery=switches.deadlock_recovery,
        squeeze=switches.squeeze,
        turn_guard=switches.turn_guard,
        brake_guard=switches.brake_guard,
    )


@njit(cache=True)
def unit(vector: np.ndarray) -> np.ndarray:
    """``vector`` scaled to length 1 (a zero vector stays zero)."""
    norm = math.hypot(vector[0], vector[1])
    if norm == 0.0:
        return np.zeros(2)
    return np.array([vector[0] / norm, vector[1] / norm])


@njit(cache=True)
def rotate(vector: np.ndarray, angle_rad: float) -> np.ndarray:
    """``vector`` rotated counter-clockwise by ``angle_rad`` (negative turns right)."""
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([c * vector[0] - s * vector[1], s * vector[0] + c * vector[1]])


@njit(cache=True)
def in_velocity_obstacle(
    rel_pos: np.ndarray, rel_vel: np.ndarray, combined_radius: np.ndarray, time_horizon: float
) -> np.ndarray:
    """Whether each pair is in conflict: the discs touch within ``time_horizon`` at ``rel_vel``.

    The truncated velocity obstacle of ORCA: ``rel_vel`` is inside iff the closest approach of
    ``rel_pos - rel_vel * t`` over ``t`` in ``[0, time_horizon]`` is below the combined radius.
    Replacing ``(rel_pos, rel_vel)`` by ``(-rel_pos, -rel_vel)`` gives the same answer.

    Args:
        rel_pos: Shape ``(k, 2)``, ``p_j - p_i``.
        rel_vel: Shape ``(k, 2)``, ``v_i - v_j``.
        combined_radius: Shape ``(k,)``, sum of the two ORCA radii.
        time_horizon: Horizon of the velocity obstacle, seconds.
    """
    out = np.empty(rel_pos.shape[0], dtype=np.bool_)
    for k in range(rel_pos.shape[0]):
        px, py, vx, vy = rel_pos[k, 0], rel_pos[k, 1], rel_vel[k, 0], rel_vel[k, 1]
        speed_sq = vx * vx + vy * vy
        t = min(max((px * vx + py * vy) / speed_sq, 0.0), time_horizon) if speed_sq > 0 else 0.0
        gx, gy = px - vx * t, py - vy * t
        out[k] = gx * gx + gy * gy < combined_radius[k] * combined_radius[k]
    return out


@njit(cache=True)
def relations(
    rel_pos: np.ndarray,
    neighbor_vel: np.ndarray,
    own_vel: np.ndarray,
    direction: np.ndarray,
    combined_radius: np.ndarray,
    time_horizon: float,
    c: RuleConstants,
) -> np.ndarray:
    """Classify every neighbour from this robot's view (definitions in the module docstring).

    Returns:
        ``(k, 6)`` booleans, columns :data:`CONFLICT` ... :data:`ON_RIGHT`.
    """
    k = rel_pos.shape[0]
    table = np.zeros((k, 6), dtype=np.bool_)
    rel_vel = np.empty((k, 2))
    ex, ey = direction[0], direction[1]
    for j in range(k):
        vx, vy = neighbor_vel[j, 0], neighbor_vel[j, 1]
        rel_vel[j, 0], rel_vel[j, 1] = own_vel[0] - vx, own_vel[1] - vy
        speed = math.hypot(vx, vy)
        standing = speed < c.moving_mps
        cos_dir = 0.0 if standing else (vx * ex + vy * ey) / speed
        same = not standing and cos_dir >= c.cos_same_direction
        head_on = not standing and cos_dir <= -c.cos_head_on
        px, py = rel_pos[j, 0], rel_pos[j, 1]
        bearing = math.atan2(-px * ey + py * ex, px * ex + py * ey)
        right = -c.right_max_rad <= bearing <= -c.right_min_rad
        table[j, STANDING] = standing
        table[j, SAME_DIRECTION] = same
        table[j, HEAD_ON] = head_on
        table[j, BEHIND] = abs(bearing) >= c.behind_min_rad
        table[j, ON_RIGHT] = right and not same and not head_on
    table[:, CONFLICT] = in_velocity_obstacle(rel_pos, rel_vel, combined_radius, time_horizon)
    return table


@njit(cache=True)
def overtake_targets(
    rel: np.ndarray,
    rel_pos: np.ndarray,
    neighbor_vel: np.ndarray,
    direction: np.ndarray,
    pref_speed: float,
    combined_radius: np.ndarray,
    c: RuleConstants,
) -> np.ndarray:
    """Slower robots ahead in the own lane, moving the same way or standing (to be passed).

    A standing robot ahead is passed like a slow one (on which side:
    :func:`~corca_env.policies.corca.planning.passing_side`). "In the lane": lateral offset from
    the line of travel below the combined radius plus ``overtake_clearance_m``; once it is larger
    the lane change is done.
    """
    ex, ey = direction[0], direction[1]
    out = np.zeros(rel_pos.shape[0], dtype=np.bool_)
    for j in range(rel_pos.shape[0]):
        px, py = rel_pos[j, 0], rel_pos[j, 1]
        slower = neighbor_vel[j, 0] * ex + neighbor_vel[j, 1] * ey <= pref_speed - c.slower_mps
        in_lane = abs(-px * ey + py * ex) < combined_radius[j] + c.overtake_clearance_m
        near = math.hypot(px, py) < c.overtake_range_m
        ahead = px * ex + py * ey > 0.0
        same_way = rel[j, SAME_DIRECTION] or rel[j, STANDING]
        out[j] = same_way and ahead and slower and in_lane and near
    return out


@njit(cache=True)
def overtakers(
    rel: np.ndarray,
    rel_pos: np.ndarray,
    neighbor_vel: np.ndarray,
    own_vel: np.ndarray,
    direction: np.ndarray,
    pref_speed: float,
    c: RuleConstants,
) -> np.ndarray:
    """Faster robots behind, moving the same way, closer than ``overtake_range_m``."""
    ex, ey = direction[0], direction[1]
    own_along = max(own_vel[0] * ex + own_vel[1] * ey, pref_speed)
    out = np.zeros(rel_pos.shape[0], dtype=np.bool_)
    for j in range(rel_pos.shape[0]):
        faster = neighbor_vel[j, 0] * ex + neighbor_vel[j, 1] * ey >= own_along + c.slower_mps
        near = math.hypot(rel_pos[j, 0], rel_pos[j, 1]) < c.overtake_range_m
        out[j] = rel[j, SAME_DIRECTION] and rel[j, BEHIND] and faster and near
    return out


@njit(cache=True)
def responsibilities(
    rel: np.ndarray, overtaken_by: np.ndarray, on: RuleFlags, c: RuleConstants
) -> np.ndarray:
    """Share of the avoidance this robot takes for each neighbour (ORCA line at ``v + share u``).

    ``yield_share`` while in conflict with a crossing robot on the right (right priority) or with
    an overtaker (overtaking), else ORCA's 0.5. Changing the share only inside a conflict and
    never below 0.5 keeps the pair's shares summing to at least 1, so safety never rests on the
    other robot alone (docs/decisions.md).
    """
    out = np.full(rel.shape[0], RECIPROCAL_SHARE)
    for j in range(rel.shape[0]):
        give_way = (on.right_priority and rel[j, ON_RIGHT]) or (on.overtaking and overtaken_by[j])
        if rel[j, CONFLICT] and give_way:
            out[j] = c.yield_share
    return out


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
def compass_yields(rel_pos: np.ndarray, deadband_m: float) -> bool:
    """The deadlock-recovery convention: yield to a blocker lying east (else north) of oneself.

    ``rel_pos = p_blocker - p_self``; the pair's two views are exact negatives, so exactly one
    robot yields (outside the ``deadband_m`` edge). The order is a fixed total order of places,
    so no cycle of robots can each wait for the next (the circular four-way case).
    """
    dx, dy = rel_pos[0], rel_pos[1]
    return dx > 0.0 if abs(dx) > deadband_m else dy > 0.0
