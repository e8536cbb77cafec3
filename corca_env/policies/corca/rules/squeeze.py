"""Squeeze: a robot that ORCA stops short of a gap plans, for a while, slower with smaller margins.

At the squeeze speed the margins that grow with speed are smaller (:func:`squeeze_margins`),
which can open a gap that the full-speed disc does not fit. A squeeze, once begun, lasts
``squeeze_time_s`` (a robot inside the full-speed disc would otherwise be pushed straight back
out of the gap).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from corca_env.policies.corca.params import CorcaParams
from corca_env.policies.corca.rules.base import (
    OrcaProblem,
    OrcaSettings,
    RuleConstants,
    RuleFlags,
    RuleState,
    World,
    solve,
)
from corca_env.policies.orca.policy import planning_radius


def squeeze_margins(
    params: CorcaParams, radii_m: np.ndarray, max_speeds: np.ndarray, drive: str, dt_s: float
) -> tuple[np.ndarray, np.ndarray]:
    """ORCA radii ``(n,)`` at the squeeze speed, and the robot clearance ``(n,)`` shed meanwhile.

    The squeeze keeps only the margins that speed needs. On ``diff`` that is the tracking
    margin (speed x control step, :func:`~corca_env.policies.drive.tracking_error_bound`); the
    safety margin and the robot clearance stay (shedding them too was tried: robot contacts in
    the corridor, a robot trapped between parked ones in overtaking). On ``omni``, which does
    not turn, the safety margin and the robot clearance scale with the speed limit, so a robot
    at 0.2 of 0.7 m/s keeps 2/7 of each: two P3-ATs passing in a corridor 2 m wide then have
    0.19 m to spare instead of the full-speed discs' 0.048 m, a gap ORCA rarely finds.
    """
    o = params.orca
    speeds = np.minimum(max_speeds, params.thresholds.squeeze_speed_mps)
    radii = planning_radius(o, radii_m, speeds, drive, dt_s)
    cuts = np.zeros(len(radii_m))
    if drive == "omni":
        kept = np.divide(speeds, max_speeds, out=np.ones_like(speeds), where=max_speeds > 0)
        shed = 1.0 - kept
        radii = radii - o.safety_margin_m * shed
        cuts = params.thresholds.robot_clearance_m * shed
    return np.asarray(radii), cuts


@njit(cache=True)
def squeezed(
    slow: OrcaProblem,
    new: np.ndarray,
    world: World,
    orca: OrcaSettings,
    dt: float,
    c: RuleConstants,
) -> np.ndarray:
    """ORCA's answer to the ``slow`` problem where the full-speed answer ``new`` stops short.

    A robot is stopped short when it wants to move (preference above ``block_speed_mps``) and
    ``new`` is below that speed. Returns the squeeze answer if it moves, else ``new`` unchanged.
    """
    limit = c.block_speed_mps
    if math.hypot(slow.pref[0], slow.pref[1]) <= limit or math.hypot(new[0], new[1]) >= limit:
        return new
    answer = solve(slow, world, orca, dt)
    if math.hypot(answer[0], answer[1]) < limit:
        return new
    return answer


@njit(cache=True)
def plan(
    full: OrcaProblem,
    slow: OrcaProblem,
    i: int,
    world: World,
    orca: OrcaSettings,
    dt: float,
    on: RuleFlags,
    c: RuleConstants,
    state: RuleState,
) -> np.ndarray:
    """Robot ``i``'s ORCA velocity: the ``slow`` problem while squeezing, else the ``full`` one.

    A squeeze begins (for ``squeeze_time_s``) where the full answer stops short and the slow
    one, whose radius must be smaller, moves (:func:`squeezed`).
    """
    if state.squeeze_s[i] > 0.0:
        state.squeeze_s[i] -= dt
        return solve(slow, world, orca, dt)
    new = solve(full, world, orca, dt)
    if on.squeeze and slow.radius < full.radius:
        squeeze = squeezed(slow, new, world, orca, dt, c)
        if squeeze[0] != new[0] or squeeze[1] != new[1]:
            state.squeeze_s[i] = c.squeeze_time_s
            return squeeze
    return new
