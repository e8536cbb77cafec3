"""Deadlock recovery: a robot blocked for a while yields by the compass convention.

A robot with somewhere to go and a robot ahead within the combined radius plus
``block_range_m`` is *blocked* when it has neither moved nor been given a velocity by ORCA for
``block_time_s``, or when it has come no more than ``stuck_progress_m`` closer to its goal for
``stuck_time_s`` while no rule holds it back, its nearest such robot does not lead the way and
it is not at a passage, where passage priority orders who goes. The second test catches the
standoffs in which the robots jitter, as they do on estimated perception, and so never stand
still long enough for the first. Blocked, it yields (backs off along :func:`yield_direction`
from its nearest blocker for ``yield_time_s``) iff :func:`compass_yields` says so.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from corca_env.policies.corca.rules import passage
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
        goals: ``(n, 2)`` current goals.
        at_goal: ``(n,)`` bool.
        pref0s: ``(n, 2)`` goal-seeking preferred velocities (somewhere to go).
        prefs: ``(n, 2)`` the preferred velocities after the rules (zero: waiting on purpose).
        velocities: ``(n, 2)`` own velocities now.
        new_velocities: ``(n, 2)`` ORCA's answers this step.
        directions: ``(n, 2)`` unit directions of travel.
        radii: ``(n,)`` ORCA planning radii.
    """

    positions: np.ndarray
    goals: np.ndarray
    at_goal: np.ndarray
    pref0s: np.ndarray
    prefs: np.ndarray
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
    gaps: np.ndarray,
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
        gaps: ``(p, 3)`` the passages of those walls (:func:`~.passage.passages`; empty with
            passage priority off).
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
        wants = not p.at_goal[i] and near >= 0 and math.hypot(p.pref0s[i, 0], p.pref0s[i, 1]) > slow
        waiting = math.hypot(p.prefs[i, 0], p.prefs[i, 1]) < slow  # a rule holds it back
        leading = (
            near >= 0 and neighbors[i, near, 2] * ex + neighbors[i, near, 3] * ey > c.moving_mps
        )
        at_passage = near >= 0 and passage.near_passage(
            p.positions[i], gaps, p.radii[i] + neighbors[i, near, 4]
        )
        stuck = _stuck_clock(p, i, waiting, dt, c, state) and wants and not (leading or at_passage)
        blocked = (
            wants
            and math.hypot(p.velocities[i, 0], p.velocities[i, 1]) < slow
            and math.hypot(p.new_velocities[i, 0], p.new_velocities[i, 1]) < slow
        )
        state.blocked_s[i] = state.blocked_s[i] + dt if blocked else 0.0
        if state.blocked_s[i] < c.block_time_s and not stuck:
            continue
        state.blocked_s[i] = 0.0
        state.best_goal_m[i] = np.inf  # the stuck clock starts afresh at the next step
        blocker = np.ascontiguousarray(neighbors[i, near, 0:2])
        if compass_yields(blocker, c.compass_deadband_m):
            state.yield_s[i] = c.yield_time_s
            need = p.radii[i] + c.yield_speed_mps * c.yield_time_s
            state.yield_dirs[i] = yield_direction(p.positions[i], blocker, walls, need)


@njit(cache=True)
def _stuck_clock(
    p: Progress, i: int, waiting: bool, dt: float, c: RuleConstants, state: RuleState
) -> bool:
    """Advance robot ``i``'s stuck clock; whether it has run ``stuck_time_s`` (never if 0).

    The clock restarts when the robot comes ``stuck_progress_m`` closer to its goal than its
    nearest so far, gets a new goal, is at its goal or is ``waiting`` (held back by a rule).
    """
    d = math.hypot(p.goals[i, 0] - p.positions[i, 0], p.goals[i, 1] - p.positions[i, 1])
    same_goal = (
        p.goals[i, 0] == state.stuck_goals[i, 0] and p.goals[i, 1] == state.stuck_goals[i, 1]
    )
    fresh = waiting or not same_goal or d < state.best_goal_m[i] - c.stuck_progress_m
    if p.at_goal[i] or fresh:
        state.stuck_goals[i] = p.goals[i]
        state.best_goal_m[i] = d
        state.stuck_s[i] = 0.0
        return False
    state.stuck_s[i] += dt
    return c.stuck_time_s > 0.0 and state.stuck_s[i] >= c.stuck_time_s
