"""Perceived neighbours: which other robots each robot knows about, and how well.

This is the standard ORCA sensing assumption (relative position, velocity and radius of nearby
robots). It is one :class:`~corca_env.sensors.base.Sensor` of the suite, so that an estimator
working from sonar alone can replace it without touching policies or the env.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numba
import numpy as np

from corca_env.config import PerceptionConfig
from corca_env.geometry import segment_blocked
from corca_env.sensors.base import SensorInput, SensorScene


@dataclass(frozen=True)
class PerceivedNeighbors:
    """Every robot's perceived neighbours, nearest first.

    Attributes:
        table: ``(N, K, 5)`` rows ``(rel_px, rel_py, vx, vy, radius)`` in the world frame, with
            ``K`` the largest count; row ``i`` holds robot ``i``'s neighbours, padded with zeros
            past ``counts[i]``.
        counts: Number of perceived neighbours of each robot, ``(N,)``.
    """

    table: np.ndarray
    counts: np.ndarray

    def of(self, robot: int) -> np.ndarray:
        """Robot ``robot``'s perceived neighbours, ``(k, 5)``."""
        return self.table[robot, : self.counts[robot]]


class ExactNeighbors:
    """The ``neighbors`` sensor of the simulator's exact state (the standard ORCA assumption).

    Robots within ``range_m`` (optionally in line of sight), with optional seeded Gaussian
    noise on position and velocity. Its reading is a :class:`PerceivedNeighbors`.

    Args:
        config: Range, line of sight and noise.
    """

    name = "neighbors"

    def __init__(self, config: PerceptionConfig) -> None:
        self.config = config
        self.cutoff_m = config.range_m
        self._walls = np.zeros((0, 4))
        self._radii = np.zeros(0)
        self._rng = np.random.default_rng(0)

    def reset(self, scene: SensorScene, rng: np.random.Generator) -> None:
        """Take the episode's walls (line of sight) and radii; noise is drawn from ``rng``."""
        self._walls = scene.walls.reshape(-1, 4)
        self._radii = scene.radii_m
        self._rng = rng

    def measure(self, truth: SensorInput, readings: dict[str, Any]) -> PerceivedNeighbors:
        """Every robot's perceived neighbours after the step, nearest first."""
        offsets, candidates, distances = truth.near
        table, counts = _neighbor_table(
            truth.poses[:, :2],
            truth.velocities,
            self._radii,
            offsets,
            candidates,
            distances,
            self._walls,
            self.config.range_m,
            self.config.line_of_sight,
        )
        return PerceivedNeighbors(table=self._add_noise(table, counts, self._rng), counts=counts)

    def _add_noise(
        self, table: np.ndarray, counts: np.ndarray, rng: np.random.Generator
    ) -> np.ndarray:
        """Add seeded Gaussian noise to the perceived positions and velocities (padding stays 0)."""
        config = self.config
        if config.position_noise_std_m == 0 and config.velocity_noise_std_mps == 0:
            return table
        noise = rng.normal(0.0, 1.0, table[..., :4].shape)
        noise[..., :2] *= config.position_noise_std_m
        noise[..., 2:] *= config.velocity_noise_std_mps
        noise[np.arange(table.shape[1])[None, :] >= counts[:, None]] = 0.0
        table[..., :4] += noise
        return table


@numba.njit(cache=True)
def _neighbor_table(
    positions: np.ndarray,
    velocities: np.ndarray,
    radii: np.ndarray,
    offsets: np.ndarray,
    candidates: np.ndarray,
    distances: np.ndarray,
    walls: np.ndarray,
    range_m: float,
    line_of_sight: bool,
) -> tuple[np.ndarray, np.ndarray]:
    """Exact perceived-neighbour table and counts (see :class:`PerceivedNeighbors`).

    The table is ``(N, K, 5)`` with ``K`` the largest count, so it stays small in big crowds.
    """
    n = positions.shape[0]
    counts = np.zeros(n, dtype=np.int64)
    order = np.empty(candidates.shape[0], dtype=np.int64)
    dist = np.empty(candidates.shape[0])
    for i in range(n):
        lo = offsets[i]
        k = 0
        for c in range(lo, offsets[i + 1]):
            j, d = candidates[c], distances[c]
            if d > range_m:
                continue
            if line_of_sight and segment_blocked(
                positions[i, 0], positions[i, 1], positions[j, 0], positions[j, 1], walls
            ):
                continue
            # insertion into the list sorted by distance (ties keep index order)
            slot = lo + k
            while slot > lo and dist[slot - 1] > d:
                dist[slot] = dist[slot - 1]
                order[slot] = order[slot - 1]
                slot -= 1
            dist[slot] = d
            order[slot] = j
            k += 1
        counts[i] = k
    width = max(counts.max(), 1) if n else 1
    table = np.zeros((n, width, 5))
    for i in range(n):
        for slot in range(counts[i]):
            j = order[offsets[i] + slot]
            table[i, slot, 0] = positions[j, 0] - positions[i, 0]
            table[i, slot, 1] = positions[j, 1] - positions[i, 1]
            table[i, slot, 2] = velocities[j, 0]
            table[i, slot, 3] = velocities[j, 1]
            table[i, slot, 4] = radii[j]
    return table, counts
