"""Keep left: while robots not moving the same way are near, follow a lane left of the goal line."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from corca_env.policies.corca.rules.base import (
    SAME_DIRECTION,
    Neighborhood,
    RuleConstants,
    RuleState,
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
def others_near(nb: Neighborhood, c: RuleConstants) -> bool:
    """Whether a robot not moving the same way is closer than ``lane_range_m``."""
    for j in range(nb.rel_pos.shape[0]):
        near = math.hypot(nb.rel_pos[j, 0], nb.rel_pos[j, 1]) < c.lane_range_m
        if not nb.rel[j, SAME_DIRECTION] and near:
            return True
    return False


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
