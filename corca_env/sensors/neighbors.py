"""Perceived neighbours: which other robots each robot knows about, and how well.

This is the standard ORCA sensing assumption (relative position, velocity and radius of nearby
robots). It sits behind :class:`NeighborPerception` so that an estimator working from sonar alone
can replace it without touching policies or the env.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from corca_env.config import PerceptionConfig
from corca_env.geometry import segments_intersect


@dataclass(frozen=True)
class PerceivedNeighbors:
    """Every robot's perceived neighbours, nearest first.

    Attributes:
        table: ``(N, N - 1, 5)`` rows ``(rel_px, rel_py, vx, vy, radius)`` in the world frame;
            row ``i`` holds robot ``i``'s neighbours, padded with zeros past ``counts[i]``.
        counts: Number of perceived neighbours of each robot, ``(N,)``.
    """

    table: np.ndarray
    counts: np.ndarray

    def of(self, robot: int) -> np.ndarray:
        """Robot ``robot``'s perceived neighbours, ``(k, 5)``."""
        return self.table[robot, : self.counts[robot]]


class NeighborPerception(Protocol):
    """Turns the true robot states into what each robot perceives of the others."""

    def perceive(
        self,
        positions: np.ndarray,
        velocities: np.ndarray,
        radii: np.ndarray,
        visible: np.ndarray,
        walls: np.ndarray,
        rng: np.random.Generator,
    ) -> PerceivedNeighbors:
        """Perceived neighbours of every robot.

        Args:
            positions: ``(N, 2)`` robot centres.
            velocities: ``(N, 2)`` robot velocities.
            radii: ``(N,)`` bounding-disc radii.
            visible: ``(N,)`` robots that take part (others are never perceived).
            walls: ``(W, 2, 2)`` wall segments (for line of sight).
            rng: Source of the noise draws.
        """
        ...


class RangePerception:
    """Robots within ``range_m`` (optionally in line of sight), with optional Gaussian noise."""

    def __init__(self, config: PerceptionConfig) -> None:
        self.config = config

    def perceive(
        self,
        positions: np.ndarray,
        velocities: np.ndarray,
        radii: np.ndarray,
        visible: np.ndarray,
        walls: np.ndarray,
        rng: np.random.Generator,
    ) -> PerceivedNeighbors:
        """See :meth:`NeighborPerception.perceive`."""
        n = len(positions)
        rel = positions[None, :, :] - positions[:, None, :]  # rel[i, j] = p_j - p_i
        dist = np.hypot(rel[..., 0], rel[..., 1])
        seen = (dist <= self.config.range_m) & visible[None, :] & visible[:, None]
        np.fill_diagonal(seen, False)
        if self.config.line_of_sight and len(walls):
            i, j = np.nonzero(seen)
            blocked = segments_intersect(positions[i], positions[j], walls)
            seen[i[blocked], j[blocked]] = False
        key = np.where(seen, dist, np.inf)
        order = np.argsort(key, axis=1, kind="stable")[:, : n - 1]
        counts = seen.sum(axis=1)
        rows = np.arange(n)[:, None]
        table = np.concatenate(
            (
                rel[rows, order],
                np.broadcast_to(velocities[None, :, :], (n, n, 2))[rows, order],
                radii[order][..., None],
            ),
            axis=-1,
        )
        table = self._add_noise(table, rng)
        table[np.arange(n - 1)[None, :] >= counts[:, None]] = 0.0
        return PerceivedNeighbors(table=table, counts=counts)

    def _add_noise(self, table: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        if self.config.position_noise_std_m > 0:
            table[..., 0:2] += rng.normal(0.0, self.config.position_noise_std_m, table[..., 0:2].shape)
        if self.config.velocity_noise_std_mps > 0:
            table[..., 2:4] += rng.normal(
                0.0, self.config.velocity_noise_std_mps, table[..., 2:4].shape
            )
        return table
