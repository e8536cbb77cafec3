"""The sensor suite a configuration asks for: the sonar ring, then the neighbour sensor."""

from __future__ import annotations

from corca_env.config import EnvConfig
from corca_env.sensors.base import Sensor, SensorSuite
from corca_env.sensors.neighbors import ExactNeighbors
from corca_env.sensors.sonar import SonarRing
from corca_env.sensors.sonar_neighbors import SonarNeighbors


def sensor_suite(config: EnvConfig, num_robots: int) -> SensorSuite:
    """``sonar`` (the ring) and ``neighbors`` (what ORCA-style policies perceive of others).

    ``perception.model``: ``exact`` reads the simulator's state (optionally noisy); ``sonar``
    estimates it from each robot's own ranges.
    """
    ring = SonarRing(config.sonar, config.robot.radius_m)
    neighbors: Sensor
    if config.perception.model == "sonar":
        neighbors = SonarNeighbors(config, num_robots)
    else:
        neighbors = ExactNeighbors(config.perception)
    return SensorSuite((ring, neighbors))
