"""Group stalls: two or more stalled robots at one location, a deadlock that noise cannot hide.

The paper's deadlock needs halted robots (below ``v_halt_mps`` for ``t_halt_s``). Robots whose
speed estimate jitters, or that dither in a standoff, never halt, so that count reads 0 while
they stand still. A **group stall** asks only for no progress: a connected component, with at
least two members, of the zone-overlap graph (the PCS zones of the deadlock monitor) among the
*stalled* robots (no ``progress_eps_m`` of progress for ``t_deadlock_s``). It is counted once per
formation, i.e. once for each such group none of whose members was in a group at the previous
step. A robot waiting alone, however long, is no group stall.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from corca_env.metrics.monitor import find_root, union_sets


class GroupStallMonitor:
    """Counts group-stall formations and group-stalled robot-steps, one step at a time.

    Args:
        zone_radii_m: ``(N,)`` PCS zone radius of each robot (radius + speed x horizon).
    """

    def __init__(self, zone_radii_m: np.ndarray) -> None:
        self._zones = np.asarray(zone_radii_m, dtype=float)
        self._none = np.zeros(len(self._zones), dtype=bool)
        self._none.flags.writeable = False  # shared "nobody grouped" answer
        self._grouped = self._none
        self.group_stalls = 0
        self.group_stall_steps = 0

    def update(self, positions: np.ndarray, stalled: np.ndarray) -> np.ndarray:
        """Fold one step in; return ``(N,)`` the robots in a group stall now."""
        if np.count_nonzero(stalled) < 2:  # the common case: no group can exist
            self._grouped = self._none
            return self._none
        grouped = np.zeros(len(self._zones), dtype=bool)
        self.group_stalls += _group(positions, stalled, self._zones, self._grouped, grouped)
        self._grouped = grouped
        self.group_stall_steps += int(np.count_nonzero(grouped))
        return grouped


@njit(cache=True)
def _group(
    positions: np.ndarray,
    stalled: np.ndarray,
    zones: np.ndarray,
    before: np.ndarray,
    grouped: np.ndarray,
) -> int:
    """Mark ``grouped`` (in place) and return how many groups formed this step.

    Union-find over the pairs of stalled robots whose zones overlap; a group (a component of at
    least two) forms when none of its members was grouped at the step ``before``.
    """
    n = positions.shape[0]
    parent = np.arange(n)
    for i in range(n):
        if not stalled[i]:
            continue
        for j in range(i + 1, n):
            if not stalled[j]:
                continue
            dx, dy = positions[i, 0] - positions[j, 0], positions[i, 1] - positions[j, 1]
            if math.hypot(dx, dy) < zones[i] + zones[j]:
                union_sets(parent, i, j)
    size = np.zeros(n, dtype=np.int64)
    old = np.zeros(n, dtype=np.bool_)
    for i in range(n):
        if stalled[i]:
            r = find_root(parent, i)
            size[r] += 1
            old[r] = old[r] or before[i]
    formed = 0
    for i in range(n):
        if stalled[i] and size[find_root(parent, i)] >= 2:
            grouped[i] = True
    for r in range(n):
        if size[r] >= 2 and not old[r]:
            formed += 1
    return formed
