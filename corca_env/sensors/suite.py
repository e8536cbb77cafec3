"""The sensor suite a configuration asks for: the sonar ring, then the neighbour sensor."""

from __future__ import annotations

from corca_env.config import EnvConfig
from corca_env.sensors.base import SensorSuite
from corca_env.sensors.neighbors import ExactNeighbors
from corca_env.sensors.sonar import SonarRing


def sensor_suite(config: EnvConfig) -> SensorSuite:
    """``sonar`` (the ring) and ``neighbors`` (what ORCA-style policies perceive of others)."""
    ring = SonarRing(config.sonar, config.robot.radius_m)
    return SensorSuite((ring, ExactNeighbors(config.perception)))
