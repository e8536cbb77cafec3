"""Prefer left turns: rotate the preference left while, kept, it collides within the horizon."""

from __future__ import annotations

import numpy as np
from numba import njit

from corca_env.policies.corca.rules.base import (
    SAME_DIRECTION,
    Neighborhood,
    RuleConstants,
    in_velocity_obstacle,
    rotate,
)


@njit(cache=True)
def turn_left(
    nb: Neighborhood, pref: np.ndarray, passing: np.ndarray, time_horizon: float, c: RuleConstants
) -> np.ndarray:
    """``pref`` rotated left by ``left_turn_deg`` if it conflicts with a robot it is not passing.

    Robots moving the same way and overtake targets (``passing``, :mod:`.overtaking` steers
    round them) do not count: the rule is about head-on, crossing and standing robots.
    """
    if pref[0] == 0.0 and pref[1] == 0.0:
        return pref
    wish = in_velocity_obstacle(nb.rel_pos, pref - nb.neighbor_vel, nb.combined, time_horizon)
    for j in range(nb.rel_pos.shape[0]):
        if not nb.rel[j, SAME_DIRECTION] and not passing[j] and wish[j]:
            return rotate(pref, c.left_turn_rad)
    return pref
