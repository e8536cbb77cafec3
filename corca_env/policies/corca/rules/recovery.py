"""Deadlock recovery: a robot blocked for a while yields by the compass convention.

A robot is *blocked* when it has somewhere to go but neither moves nor is given a velocity by
ORCA, with a robot ahead within the combined radius plus ``block_range_m``. Blocked for
``block_time_s``, it yields (backs off along :func:`yield_direction` from its nearest blocker
for ``yield_time_s``) iff :func:`compass_yields` says so.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from corca_env.policies.corca.rules.base import (
    RuleConstants,
    RuleState,
    free_distance,
    rotate,
    unit,
)


class Progress(NamedTuple):
    """What recovery reads of ``n`` robots' progress this step.

    Attributes:
        positions: ``(n, 2)`` own positions.
        at_goal: ``(n,)`` bool.
        pref0s: ``(n, 2)`` goal-seeking preferred velocities (somewhere to go).
        velocities: ``(n, 2)`` own velocities now.
        new_velocities: ``(n, 2)`` ORCA's answers this step.
        directions: ``(n, 2)`` unit directions of travel.
        radii: ``(n,)`` ORCA planning radii.
    """

    positions: np.ndarray
    at_goal: np.ndarray
    pref0s: np.ndarray
    velocities: np.ndarray
    new_velocities: np.ndarray
    directions: np.ndarray
    radii: np.ndarray


@njit(cache=True)
def compass_yields(rel_pos: np.ndarray, deadband_m: float) -> bool:
    """The deadlock-recovery convention: yield to a blocker lying east (else north) of oneself.

    ``rel_pos = p_blocker - p_self``; the pair's two views are exact negatives, so exactly one
    robot yields (outside the ``deadband_m`` edge). The order is a fixed total order of places,
    so no cycle of robots can each wait for the next (the circular four-way case).
    """
    dx, dy = rel_pos[0], rel_pos[1]
    return dx > 0.0 if abs(dx) > deadband_m else dy > 0.0


@njit(cache=True)
def yield_direction(
    position: np.ndarray, blocker: np.ndarray, walls: np.ndarray, need: float
) -> np.ndarray:
    """Where a yielding robot backs off: straight away from its blocker, else sideways.

    Away from the blocker if the walls leave ``need`` metres that way; otherwise the first of
    the two perpendiculars (the away direction turned left, then right) that does; otherwise
    straight away. A robot pinned against a wall by its blocker thus steps aside instead of
    pressing into the wall (which left three robots at a wall yielding forever in one hour of
    roaming).
    """
    away = -unit(blocker)
    for angle in (0.0, 0.5 * math.pi, -0.5 * math.pi):
        candidate = rotate(away, angle)
        if free_distance(position, candidate, walls, need) >= need:
            return candidate
    return away


@njit(cache=True)
def back_away(
    state: RuleState, i: int, max_speed: float, dt: float, c: RuleConstants
) -> np.ndarray:
    """Robot ``i``'s preferred velocity while it yields; advances its yield clock."""
    state.yield_s[i] -= dt
    return state.yield_dirs[i] * min(c.yield_speed_mps, max_speed)


@njit(cache=True)
def advance_recovery(
    progress: Progress,
    neighbors: np.ndarray,
    counts: np.ndarray,
    walls: np.ndarray,
    dt: float,
    c: RuleConstants,
    state: RuleState,
) -> None:
    """Advance each block clock; when one expires, apply the compass rule (module docstring).

    Robots already yielding skip.

    Args:
        progress: The robots' state and ORCA's answers this step.
        neighbors: ``(n, K, 5)`` perceived neighbours, relative positions, clearance included.
        counts: ``(n,)`` valid neighbour rows.
        walls: ``(m, 4)`` known wall segments.
        dt: Control step, seconds.
        c: Rule thresholds.
        state: Rule state, updated in place.
    """
    slow = c.block_speed_mps
    p = progress
    for i in range(p.at_goal.shape[0]):
        if state.yield_s[i] > 0.0:
            continue
        ex, ey = p.directions[i, 0], p.directions[i, 1]
        near, near_dist = -1, np.inf
        for j in range(counts[i]):
            px, py = neighbors[i, j, 0], neighbors[i, j, 1]
            dist = math.hypot(px, py)
            ahead = px * ex + py * ey > 0.0
            close = dist < p.radii[i] + neighbors[i, j, 4] + c.block_range_m
            if ahead and close and dist < near_dist:
                near, near_dist = j, dist
        blocked = (
            not p.at_goal[i]
            and near >= 0
            and math.hypot(p.pref0s[i, 0], p.pref0s[i, 1]) > slow
            and math.hypot(p.velocities[i, 0], p.velocities[i, 1]) < slow
            and math.hypot(p.new_velocities[i, 0], p.new_velocities[i, 1]) < slow
        )
        state.blocked_s[i] = state.blocked_s[i] + dt if blocked else 0.0
        if state.blocked_s[i] < c.block_time_s:
            continue
        state.blocked_s[i] = 0.0
        blocker = np.ascontiguousarray(neighbors[i, near, 0:2])
        if compass_yields(blocker, c.compass_deadband_m):
            state.yield_s[i] = c.yield_time_s
            need = p.radii[i] + c.yield_speed_mps * c.yield_time_s
            state.yield_dirs[i] = yield_direction(p.positions[i], blocker, walls, need)
