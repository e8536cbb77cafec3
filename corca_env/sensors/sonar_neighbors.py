"""The ``neighbors`` sensor of ``perception.model: sonar``: each robot's own sonar tracker.

It replaces the exact table with :class:`~corca_env.sensors.sonar_tracker.SonarTracker`'s
estimate, computed from the ``sonar`` reading of the same step and each robot's own pose; the
other robots' states never enter it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from corca_env.config import EnvConfig
from corca_env.sensors.base import SensorInput, SensorScene
from corca_env.sensors.neighbors import PerceivedNeighbors
from corca_env.sensors.sonar_tracker import SonarTracker


class SonarNeighbors:
    """Perceived neighbours estimated from every robot's own sonar ranges.

    Args:
        config: The env configuration (tracker parameters, sonar model, robot size).
        num_robots: Number of robots.
    """

    name = "neighbors"
    cutoff_m = 0.0  # reads no other robot: the sonar reading is its only input about them

    def __init__(self, config: EnvConfig, num_robots: int) -> None:
        self.config = config
        self.num_robots = num_robots
        self.tracker: SonarTracker | None = None

    def reset(self, scene: SensorScene, rng: np.random.Generator) -> None:
        """A fresh tracker for the episode's map (no random draws)."""
        self.tracker = SonarTracker(
            self.config.perception.tracker,
            self.config.sonar,
            self.config.robot.radius_m,
            scene.corners_body,
            scene.walls,
            self.num_robots,
            scene.dt_s,
        )

    def measure(self, truth: SensorInput, readings: dict[str, Any]) -> PerceivedNeighbors:
        """Each robot's tracks after folding in its own sonar ranges and own pose."""
        if self.tracker is None:
            raise RuntimeError("SonarNeighbors.measure() before reset()")
        table, counts = self.tracker.update(
            readings["sonar"], truth.poses, truth.velocities, truth.visible
        )
        return PerceivedNeighbors(table=table, counts=counts)
