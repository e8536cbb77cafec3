"""Goal schedules: which goal each robot heads for, and what happens when it arrives.

``park`` and ``remove`` keep one goal per robot and park an arrived robot there; ``roam`` gives
an arrived robot its next waypoint, cycling the scenario's waypoints or, where the scenario has
a pool, drawing one that no robot is heading for from the seeded dispatch generator.
"""

from __future__ import annotations

import numpy as np

from corca_env.scenarios.spec import ScenarioSpec

POOL_MATCH_M = 1e-9
"""A pool waypoint is taken when some robot's goal lies this close to it."""


class GoalSchedule:
    """Every robot's current goal, its parked flag and its count of goals reached.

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
        self.goals = self._waypoints[:, 0].copy()
        self.parked = np.zeros(n, dtype=bool)
        self.goals_reached = np.zeros(n, dtype=np.int64)

    def arrive(self, arrived: np.ndarray) -> None:
        """Count the arrivals; park the robots or give them their next goal (a new array)."""
        self.goals_reached += arrived
        if not self.roam:
            self.parked |= arrived
            return
        if self._pool is None:
            self._leg += arrived
            legs = self._waypoints.shape[1]
            self.goals = self._waypoints[np.arange(len(self._leg)), self._leg % legs].copy()
            return
        pool = self._pool
        goals = self.goals.copy()
        for i in np.flatnonzero(arrived):  # in index order, each from the seeded dispatch stream
            gaps = np.hypot(*(pool[:, None, :] - goals[None, :, :]).transpose(2, 0, 1))
            free = np.flatnonzero(~(gaps < POOL_MATCH_M).any(axis=1))
            goals[i] = pool[free[self._rng.integers(len(free))]]
        self.goals = goals
