"""The C-ORCA traffic rules as pure functions of one robot's own view of its neighbours.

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
  along ``e`` than oneself, closer than ``overtake_range_m``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from corca_env.policies.corca.params import RuleSwitches, RuleThresholds

RECIPROCAL_SHARE = 0.5
"""ORCA's reciprocal share of the avoidance (RVO2), the floor of every C-ORCA share."""


def unit(vector: np.ndarray) -> np.ndarray:
    """``vector`` scaled to length 1 (a zero vector stays zero)."""
    norm = math.hypot(float(vector[0]), float(vector[1]))
    return np.zeros(2) if norm == 0.0 else np.asarray(vector, dtype=np.float64) / norm


def left_normal(direction: np.ndarray) -> np.ndarray:
    """``direction`` turned 90 degrees counter-clockwise (towards its left)."""
    return np.array([-direction[1], direction[0]], dtype=np.float64)


def rotate(vector: np.ndarray, angle_rad: float) -> np.ndarray:
    """``vector`` rotated counter-clockwise by ``angle_rad`` (negative turns right)."""
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([c * vector[0] - s * vector[1], s * vector[0] + c * vector[1]])


def bearings(rel_pos: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """Angle of each ``rel_pos`` row from ``direction``, CCW positive, in ``(-pi, pi]``."""
    forward = rel_pos @ direction
    left = rel_pos @ left_normal(direction)
    return np.arctan2(left, forward)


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
    return _in_velocity_obstacle(
        np.ascontiguousarray(rel_pos, dtype=np.float64),
        np.ascontiguousarray(rel_vel, dtype=np.float64),
        np.ascontiguousarray(combined_radius, dtype=np.float64),
        float(time_horizon),
    )


@numba.njit(cache=True)
def _in_velocity_obstacle(
    rel_pos: np.ndarray, rel_vel: np.ndarray, combined_radius: np.ndarray, time_horizon: float
) -> np.ndarray:
    """Compiled body of :func:`in_velocity_obstacle`."""
    out = np.empty(rel_pos.shape[0], dtype=np.bool_)
    for k in range(rel_pos.shape[0]):
        px, py, vx, vy = rel_pos[k, 0], rel_pos[k, 1], rel_vel[k, 0], rel_vel[k, 1]
        speed_sq = vx * vx + vy * vy
        t = min(max((px * vx + py * vy) / speed_sq, 0.0), time_horizon) if speed_sq > 0 else 0.0
        gx, gy = px - vx * t, py - vy * t
        out[k] = gx * gx + gy * gy < combined_radius[k] * combined_radius[k]
    return out


@dataclass(frozen=True)
class PairRelations:
    """How each perceived neighbour relates to this robot (boolean arrays of shape ``(k,)``).

    Attributes:
        conflict: In the pair's velocity obstacle (see the module docstring).
        standing: Slower than ``moving_mps``.
        same_direction: Moving roughly along the own direction of travel.
        head_on: Moving roughly against it.
        behind: Bearing within ``behind_deg`` of straight behind.
        on_right: A crossing robot on the right.
    """

    conflict: np.ndarray
    standing: np.ndarray
    same_direction: np.ndarray
    head_on: np.ndarray
    behind: np.ndarray
    on_right: np.ndarray


def relations(
    rel_pos: np.ndarray,
    neighbor_vel: np.ndarray,
    own_vel: np.ndarray,
    direction: np.ndarray,
    combined_radius: np.ndarray,
    time_horizon: float,
    th: RuleThresholds,
) -> PairRelations:
    """Classify every neighbour from this robot's view (definitions in the module docstring)."""
    speed = np.hypot(neighbor_vel[:, 0], neighbor_vel[:, 1])
    standing = speed < th.moving_mps
    with np.errstate(invalid="ignore", divide="ignore"):
        cos_dir = np.where(standing, 0.0, (neighbor_vel @ direction) / speed)
    same = ~standing & (cos_dir >= math.cos(math.radians(th.same_direction_deg)))
    head_on = ~standing & (cos_dir <= -math.cos(math.radians(th.head_on_deg)))
    bearing = bearings(rel_pos, direction)
    right = (bearing >= -math.radians(th.right_max_deg)) & (
        bearing <= -math.radians(th.right_min_deg)
    )
    return PairRelations(
        conflict=in_velocity_obstacle(
            rel_pos, own_vel - neighbor_vel, combined_radius, time_horizon
        ),
        standing=standing,
        same_direction=same,
        head_on=head_on,
        behind=np.abs(bearing) >= math.pi - math.radians(th.behind_deg),
        on_right=right & ~same & ~head_on,
    )


def overtake_targets(
    rel: PairRelations,
    rel_pos: np.ndarray,
    neighbor_vel: np.ndarray,
    direction: np.ndarray,
    pref_speed: float,
    combined_radius: np.ndarray,
    th: RuleThresholds,
) -> np.ndarray:
    """Slower robots ahead in the own lane, moving the same way or standing (to be passed).

    A standing robot ahead is passed like a slow one, on the right, so that passing never uses
    the left (slow) lane. "In the lane": lateral offset from the line of travel below the
    combined radius plus ``overtake_clearance_m``; once it is larger the lane change is done.
    """
    dist = np.hypot(rel_pos[:, 0], rel_pos[:, 1])
    slower = neighbor_vel @ direction <= pref_speed - th.slower_mps
    lateral = np.abs(rel_pos @ left_normal(direction))
    in_lane = lateral < combined_radius + th.overtake_clearance_m
    near = dist < th.overtake_range_m
    ahead = rel_pos @ direction > 0.0
    same_way = rel.same_direction | rel.standing
    return np.asarray(same_way & ahead & slower & in_lane & near)


def overtakers(
    rel: PairRelations,
    rel_pos: np.ndarray,
    neighbor_vel: np.ndarray,
    own_vel: np.ndarray,
    direction: np.ndarray,
    th: RuleThresholds,
) -> np.ndarray:
    """Faster robots behind, moving the same way, closer than ``overtake_range_m``."""
    dist = np.hypot(rel_pos[:, 0], rel_pos[:, 1])
    faster = neighbor_vel @ direction >= own_vel @ direction + th.slower_mps
    return np.asarray(rel.same_direction & rel.behind & faster & (dist < th.overtake_range_m))


def responsibilities(
    rel: PairRelations, overtaken_by: np.ndarray, rules: RuleSwitches, th: RuleThresholds
) -> np.ndarray:
    """Share of the avoidance this robot takes for each neighbour (ORCA line at ``v + share u``).

    ``yield_share`` while in conflict with a crossing robot on the right (right priority) or with
    an overtaker (overtaking), else ORCA's 0.5. Changing the share only inside a conflict and
    never below 0.5 keeps the pair's shares summing to at least 1, so safety never rests on the
    other robot alone (shared/CORCA-NOTES.md item 4).
    """
    give_way = np.zeros(rel.conflict.shape, dtype=bool)
    if rules.right_priority:
        give_way |= rel.on_right
    if rules.overtaking:
        give_way |= overtaken_by
    return np.where(rel.conflict & give_way, th.yield_share, RECIPROCAL_SHARE)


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
    axis = goal - lane_start
    length = math.hypot(float(axis[0]), float(axis[1]))
    if length == 0.0 or speed == 0.0:
        return np.asarray(unit(goal - position) * speed)
    along = axis / length
    s = float((position - lane_start) @ along) + lookahead_m
    if s >= length:
        return np.asarray(unit(goal - position) * speed)
    fade = min(1.0, (length - s) / (2.0 * lookahead_m))
    target = lane_start + along * s + left_normal(along) * offset_m * fade
    return np.asarray(unit(target - position) * speed)


def compass_yields(rel_pos: np.ndarray, deadband_m: float) -> bool:
    """The deadlock-recovery convention: yield to a blocker lying east (else north) of oneself.

    ``rel_pos = p_blocker - p_self``; the pair's two views are exact negatives, so exactly one
    robot yields (outside the ``deadband_m`` edge). The order is a fixed total order of places,
    so no cycle of robots can each wait for the next (the circular four-way case).
    """
    dx, dy = float(rel_pos[0]), float(rel_pos[1])
    return dx > 0.0 if abs(dx) > deadband_m else dy > 0.0


def back_away_direction(rel_pos: np.ndarray) -> np.ndarray:
    """Unit direction of a yield: straight away from the blocker."""
    return -unit(rel_pos)
