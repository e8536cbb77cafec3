"""The sensor interface: what every sensor of a robot team measures from, and how it is run.

A sensor is a per-robot measurement model for all ``N`` robots at once: it may hold state across
steps (a tracker), is reset with the episode and measures once per control step. The truth it
samples (:class:`SensorInput`) stays inside the simulation core; policies only ever see the
readings. A :class:`SensorSuite` runs its sensors in order, so a later sensor may consume an
earlier one's reading (an estimator built on the sonar ranges), and every sensor draws from the
one sensor generator of the episode in that order.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple, Protocol

import numpy as np

from corca_env.sensors.grid import near_pairs


class SensorScene(NamedTuple):
    """What every robot knows before the episode starts: the map and the robots' build.

    Attributes:
        walls: ``(W, 2, 2)`` known wall segments.
        radii_m: ``(N,)`` bounding-disc radii.
        corners_body: ``(4, 2)`` footprint corners in the body frame.
        dt_s: Control step.
    """

    walls: np.ndarray
    radii_m: np.ndarray
    corners_body: np.ndarray
    dt_s: float


class SensorInput(NamedTuple):
    """The world's truth after a step, which physical sensors sample (never handed to a policy).

    Attributes:
        poses: ``(N, 3)`` rows ``(x, y, heading)``.
        velocities: ``(N, 2)`` world-frame velocities.
        turn_rates: ``(N,)``.
        visible: ``(N,)`` robots in play (others are seen by no one).
        near: :func:`~corca_env.sensors.grid.near_pairs` candidates within the suite's cut-off.
    """

    poses: np.ndarray
    velocities: np.ndarray
    turn_rates: np.ndarray
    visible: np.ndarray
    near: tuple[np.ndarray, np.ndarray, np.ndarray]


class Sensor(Protocol):
    """One measurement model for every robot, stateful across steps if it needs to be."""

    @property
    def name(self) -> str:
        """Key of the reading in the suite's readings."""
        ...

    @property
    def cutoff_m(self) -> float:
        """Largest robot-centre distance at which this sensor can see another robot."""
        ...

    def reset(self, scene: SensorScene, rng: np.random.Generator) -> None:
        """Start an episode in ``scene``; ``rng`` is the episode's sensor generator."""
        ...

    def measure(self, truth: SensorInput, readings: dict[str, Any]) -> Any:
        """This step's reading for all robots; ``readings`` holds the earlier sensors' ones."""
        ...


@dataclass
class SensorSuite:
    """Sensors run in order every step; readings by sensor name.

    Args:
        sensors: The sensors, earlier ones first (their readings feed the later ones).
    """

    sensors: tuple[Sensor, ...]

    def __post_init__(self) -> None:
        names = [s.name for s in self.sensors]
        if len(set(names)) != len(names):
            raise ValueError(f"sensor names must be unique, got {names}")
        self.cutoff_m = max((s.cutoff_m for s in self.sensors), default=0.0)

    def reset(self, scene: SensorScene, rng: np.random.Generator) -> None:
        """Reset every sensor for a new episode, all drawing from ``rng``."""
        for sensor in self.sensors:
            sensor.reset(scene, rng)

    def measure(
        self,
        poses: np.ndarray,
        velocities: np.ndarray,
        turn_rates: np.ndarray,
        visible: np.ndarray,
    ) -> dict[str, Any]:
        """Every sensor's reading after a step, from the step's snapshot of the world."""
        near = near_pairs(poses[:, :2], visible, self.cutoff_m)
        truth = SensorInput(poses, velocities, turn_rates, visible, near)
        readings: dict[str, Any] = {}
        for sensor in self.sensors:
            readings[sensor.name] = sensor.measure(truth, readings)
        return readings
