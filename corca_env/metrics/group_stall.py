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

import numpy as np


class GroupStallMonitor:
    """Counts group-stall formations and group-stalled robot-steps, one step at a time.

    Args:
        zone_radii_m: ``(N,)`` PCS zone radius of each robot (radius + speed x horizon).
    """

    def __init__(self, zone_radii_m: np.ndarray) -> None:
        self._zones = np.asarray(zone_radii_m, dtype=float)
        self._grouped = np.zeros(len(self._zones), dtype=bool)
        self.group_stalls = 0
        self.group_stall_steps = 0

    def update(self, positions: np.ndarray, stalled: np.ndarray) -> np.ndarray:
        """Fold one step in; return ``(N,)`` the robots in a group stall now."""
        grouped = np.zeros(len(self._zones), dtype=bool)
        if np.count_nonzero(stalled) < 2:  # the common case: no group can exist
            self._grouped = grouped
            return grouped
        members = np.flatnonzero(stalled)
        xy = positions[members]
        gaps = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))
        reach = self._zones[members][:, None] + self._zones[members][None, :]
        component = _components(gaps < reach)
        for label in np.unique(component):
            group = members[component == label]
            if len(group) < 2:
                continue
            grouped[group] = True
            if not self._grouped[group].any():
                self.group_stalls += 1
        self._grouped = grouped
        self.group_stall_steps += int(grouped.sum())
        return grouped


def _components(linked: np.ndarray) -> np.ndarray:
    """Connected-component label (the lowest member index) of each node of a symmetric graph."""
    label = np.arange(len(linked))
    while True:  # each round takes the smallest label among the neighbours: at most m rounds
        spread = np.where(linked, label[None, :], len(label)).min(axis=1)
        new = np.minimum(label, spread)
        if np.array_equal(new, label):
            return label
        label = new
