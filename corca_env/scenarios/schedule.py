"""Goal schedules: which goal each robot heads for, and what happens when it arrives.

``park`` and ``remove`` keep one goal per robot and park an arrived robot there; ``roam`` gives
an arrived robot its next waypoint, cycling the scenario's waypoints or, where the scenario has
a pool, drawing one that no robot is heading for from the seeded dispatch generator.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from corca_env.data_types import read_only
from corca_env.scenarios.spec import ScenarioSpec

POOL_MATCH_M = 1e-9
"""A pool waypoint is taken when some robot's goal lies this close to it."""


class GoalSchedule:
    """Every robot's current goal, its parked flag and its count of goals reached.

    The three arrays are read-only and replaced, never changed in place, when robots arrive:
    a step's records and observations can hold them without copies.

    Args:
        spec: The episode's scenario.
        roam: Give arrived robots their next waypoint instead of parking them.
        rng: The dispatch generator (drawn from only for pooled waypoints).
    """

    def __init__(self, spec: ScenarioSpec, roam: bool, rng: np.random.Generator) -> None:
        self.roam = roam
        self._waypoints = spec.goal_cycle() if roam else spec.waypoints
        self._pool = spec.waypoint_pool if roam else None
        self._rng = rng
        n = spec.num_robots
        self._leg = np.zeros(n, dtype=np.int64)
        self.goals = read_only(self._waypoints[:, 0].copy())
        self.parked = read_only(np.zeros(n, dtype=bool))
        self.goals_reached = read_only(np.zeros(n, dtype=np.int64))

    def arrive(self, arrived: np.ndarray) -> None:
        """Count the arrivals; park the robots or give them their next goal (new arrays)."""
        self.goals_reached = read_only(self.goals_reached + arrived)
        if not self.roam:
            self.parked = read_only(self.parked | arrived)
            return
        if self._pool is None:
            self._leg += arrived
            legs = self._waypoints.shape[1]
            self.goals = read_only(self._waypoints[np.arange(len(self._leg)), self._leg % legs])
            return
        pool = self._pool
        goals = self.goals.copy()
        free = np.empty(len(pool), dtype=np.int64)
        for i in np.flatnonzero(arrived):  # in index order, each from the seeded dispatch stream
            count = _free_waypoints(pool, goals, POOL_MATCH_M, free)
            goals[i] = pool[free[self._rng.integers(count)]]
        self.goals = read_only(goals)


@numba.njit(cache=True)
def _free_waypoints(pool: np.ndarray, goals: np.ndarray, match_m: float, free: np.ndarray) -> int:
    """Write the indices of the pool waypoints no goal lies within ``match_m`` of; their count."""
    count = 0
    for k in range(pool.shape[0]):
        taken = False
        for i in range(goals.shape[0]):
            if math.hypot(pool[k, 0] - goals[i, 0], pool[k, 1] - goals[i, 1]) < match_m:
                taken = True
                break
        if not taken:
            free[count] = k
            count += 1
    return count
