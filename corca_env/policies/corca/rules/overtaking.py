"""Overtaking: pass a slower robot ahead by a lane change; the overtaken keeps left and gives way.

The overtaker heads off its direction of travel to the passing side (:func:`overtake_side`,
:func:`lane_change_angle`) until the target is out of its lane; the overtaken robot follows its
keep-left lane (:func:`~.keep_left.lane_velocity`), does not speed up, and takes the larger
share of a conflict with its overtaker (:func:`give_way`). Definitions of *overtake target* and
*overtaker*: :mod:`.base`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from corca_env.policies.corca.rules.base import (
    BEHIND,
    CONFLICT,
    SAME_DIRECTION,
    STANDING,
    Neighborhood,
    RuleConstants,
    free_distance,
    nearest,
    rotate,
)


@njit(cache=True)
def overtake_targets(nb: Neighborhood, pref_speed: float, c: RuleConstants) -> np.ndarray:
    """Slower robots ahead in the own lane, moving the same way or standing (to be passed).

    A standing robot ahead is passed like a slow one (on which side: :func:`overtake_side`).
    "In the lane": lateral offset from the line of travel below the combined radius plus
    ``overtake_clearance_m``; once it is larger the lane change is done.
    """
    ex, ey = nb.direction[0], nb.direction[1]
    out = np.zeros(nb.rel_pos.shape[0], dtype=np.bool_)
    for j in range(nb.rel_pos.shape[0]):
        px, py = nb.rel_pos[j, 0], nb.rel_pos[j, 1]
        vx, vy = nb.neighbor_vel[j, 0], nb.neighbor_vel[j, 1]
        slower = vx * ex + vy * ey <= pref_speed - c.slower_mps
        in_lane = abs(-px * ey + py * ex) < nb.combined[j] + c.overtake_clearance_m
        near = math.hypot(px, py) < c.overtake_range_m
        ahead = px * ex + py * ey > 0.0
        same_way = nb.rel[j, SAME_DIRECTION] or nb.rel[j, STANDING]
        out[j] = same_way and ahead and slower and in_lane and near
    return out


@njit(cache=True)
def overtakers(nb: Neighborhood, pref_speed: float, c: RuleConstants) -> np.ndarray:
    """Faster robots behind, moving the same way, closer than ``overtake_range_m``."""
    ex, ey = nb.direction[0], nb.direction[1]
    own_along = max(nb.velocity[0] * ex + nb.velocity[1] * ey, pref_speed)
    out = np.zeros(nb.rel_pos.shape[0], dtype=np.bool_)
    for j in range(nb.rel_pos.shape[0]):
        along = nb.neighbor_vel[j, 0] * ex + nb.neighbor_vel[j, 1] * ey
        faster = along >= own_along + c.slower_mps
        near = math.hypot(nb.rel_pos[j, 0], nb.rel_pos[j, 1]) < c.overtake_range_m
        out[j] = nb.rel[j, SAME_DIRECTION] and nb.rel[j, BEHIND] and faster and near
    return out


@njit(cache=True)
def give_way(
    shares: np.ndarray, rel: np.ndarray, overtaken_by: np.ndarray, c: RuleConstants
) -> None:
    """Set ``yield_share`` in ``shares`` ``(k,)`` for each conflicting overtaker."""
    for j in range(rel.shape[0]):
        if rel[j, CONFLICT] and overtaken_by[j]:
            shares[j] = c.yield_share


@njit(cache=True)
def overtake_side(
    nb: Neighborhood,
    passing: np.ndarray,
    walls: np.ndarray,
    follow: bool = False,
    lanes: bool = False,
) -> float:
    """Side of the lane change past the nearest overtake target: -1 right, +1 left, 0 none.

    A moving target is passed on its right, as left-hand traffic overtakes; a standing one is an
    obstacle and is passed on the side the robot already is on. Either way the other side is
    taken when only it leaves the room a passing disc needs against the known walls
    (``combined + radius`` from the target's centre), so a robot parked off-centre in a corridor
    is passed where it can be passed at all. With ``follow`` (keep-left on, in a corridor), a
    target that leaves the room on neither side is not overtaken (0): the robot falls in behind
    it in its lane. With ``lanes`` (two keep-left lanes fit here), a robot less than a combined
    radius behind a standing target does not switch to the other side where the squeeze disc
    fits on its own (:mod:`.squeeze`): it is too close to cross in front of the target, and the
    way round it can lead into a gap between parked robots that no disc fits. ``walls`` are
    ``(m, 4)`` segments.
    """
    j = nearest(nb.rel_pos, passing)
    target = nb.position + nb.rel_pos[j]
    need = nb.combined[j] + nb.radius
    left = np.array([-nb.direction[1], nb.direction[0]])
    lateral = nb.rel_pos[j, 0] * left[0] + nb.rel_pos[j, 1] * left[1]
    standing = nb.rel[j, STANDING]
    side = -1.0 if not standing or lateral > 0.0 else 1.0
    room = free_distance(target, side * left, walls, need)
    if room < need:
        if free_distance(target, -side * left, walls, need) < need:
            return 0.0 if follow else side
        along = nb.rel_pos[j, 0] * nb.direction[0] + nb.rel_pos[j, 1] * nb.direction[1]
        squeezed = nb.combined[j] - nb.radius - nb.squeeze_cut + 2.0 * nb.squeeze_radius
        if not (lanes and standing and along < nb.combined[j] and room >= squeezed):
            side = -side
    return side


@njit(cache=True)
def lane_change_angle(
    nb: Neighborhood, passing: np.ndarray, side: float, c: RuleConstants
) -> float:
    """How far off its direction of travel an overtaker heads: at least ``overtake_angle_deg``.

    Steeper where that slight angle would not clear the nearest overtake target: the heading
    then aims at the point beside it, ``combined + overtake_clearance_m`` to the passing
    ``side`` of its centre (at most 90 degrees). A robot abreast of a parked one thus steps out
    sideways instead of steering into it.
    """
    j = nearest(nb.rel_pos, passing)
    d = nb.direction
    along = nb.rel_pos[j, 0] * d[0] + nb.rel_pos[j, 1] * d[1]
    lateral = nb.rel_pos[j, 1] * d[0] - nb.rel_pos[j, 0] * d[1]
    aside = side * lateral + nb.combined[j] + c.overtake_clearance_m
    needed = math.atan2(aside, max(along, 1e-9))
    return min(max(needed, c.overtake_angle_rad), 0.5 * math.pi)


@njit(cache=True)
def change_lane(
    nb: Neighborhood,
    pref: np.ndarray,
    speed: float,
    overtaken: bool,
    walls: np.ndarray,
    follow: bool,
    lanes: bool,
    c: RuleConstants,
) -> tuple[np.ndarray, np.ndarray]:
    """The overtaking preference and the overtake targets ``(k,)`` it steers round.

    An overtaker heads :func:`lane_change_angle` to its :func:`overtake_side` at ``speed``; an
    overtaken robot (its lane already in ``pref``) goes no faster than it moves now. ``follow``
    and ``lanes`` (two keep-left lanes fit here, :func:`.keep_left.lanes_fit`): as in
    :func:`overtake_side`.
    """
    passing = overtake_targets(nb, speed, c)
    if passing.any():
        side = overtake_side(nb, passing, walls, follow, lanes)
        if side == 0.0:
            passing[:] = False
        else:
            angle = lane_change_angle(nb, passing, side, c)
            pref = rotate(nb.direction, side * angle) * speed
    if overtaken:
        own = max(math.hypot(nb.velocity[0], nb.velocity[1]), c.moving_mps)
        pref = pref * min(1.0, own / max(speed, 1e-12))
    return pref, passing
