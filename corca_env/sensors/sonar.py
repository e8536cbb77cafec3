"""The Pioneer 3-AT 16-transducer sonar ring, for all robots in one compiled pass.

Mount poses and headings are ARIA's ``params/p3at.p`` values (docs/robot.md): 8 front and 8 rear
transducers, in ring order. ``single_ray`` casts one ray per transducer (what Stage 4.3 actually
simulates, so it reproduces the paper); ``cone`` casts ``cone_rays`` rays over the field of view
and reports the nearest return.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from corca_env.config import SonarConfig
from corca_env.geometry import cast_ring
from corca_env.sensors.base import SensorInput, SensorScene

MOUNTS_BODY_M = (
    np.array(
        [
            [147, 136], [193, 119], [227, 79], [245, 27],
            [245, -27], [227, -79], [193, -119], [147, -136],
            [-144, -136], [-189, -119], [-223, -79], [-241, -27],
            [-241, 27], [-223, 79], [-189, 119], [-144, 136],
        ],
        dtype=float,
    )
    / 1000.0
)  # fmt: skip
"""Transducer positions in the body frame (x forward, y left), metres, ring order."""

HEADINGS_DEG = np.array(
    [90, 50, 30, 10, -10, -30, -50, -90, -90, -130, -150, -170, 170, 150, 130, 90], dtype=float
)
"""Transducer headings, degrees CCW from forward, ring order."""

NUM_TRANSDUCERS = len(HEADINGS_DEG)

MOUNT_POSES_BODY = np.column_stack((MOUNTS_BODY_M, np.radians(HEADINGS_DEG)))
"""``(16, 3)`` rows ``(x_m, y_m, heading_rad)``: the ring as each robot's observation states it."""
MOUNT_POSES_BODY.flags.writeable = False


def ray_pattern(config: SonarConfig) -> tuple[np.ndarray, np.ndarray]:
    """Body-frame origins ``(16 * k, 2)`` and directions ``(16 * k,)`` of the rays the ring casts.

    Transducer ``b`` owns rays ``b * k`` to ``b * k + k - 1`` (``k = 1`` for ``single_ray``,
    ``cone_rays`` for ``cone``); its reading is the nearest of their returns.
    """
    if config.model == "single_ray":
        offsets = np.zeros(1)
    else:
        half = np.radians(config.cone_fov_deg) / 2
        offsets = np.linspace(-half, half, config.cone_rays)
    angles = np.radians(HEADINGS_DEG)[:, None] + offsets[None, :]
    return np.repeat(MOUNTS_BODY_M, len(offsets), axis=0), angles.reshape(-1)


class SonarRing:
    """Computes every robot's 16 sonar ranges from robot poses and the scene's segments.

    The ring is a :class:`~corca_env.sensors.base.Sensor` named ``sonar`` whose reading is the
    ``(N, 16)`` range array; :meth:`scan` is the same cast for explicit inputs.

    Args:
        config: Model, range limits and noise.
        footprint_radius_m: Radius of the disc about a robot's centre of rotation that covers
            its footprint (sets the neighbour cut-off: a ray can end on such a disc).
    """

    name = "sonar"

    def __init__(self, config: SonarConfig, footprint_radius_m: float = 0.0) -> None:
        self.config = config
        self._radius_m = footprint_radius_m
        self._wall_rows = np.zeros((0, 4))
        self._corners = np.zeros((4, 2))
        self._rng = np.random.default_rng(0)
        self._ray_mounts, self._ray_angles = ray_pattern(config)  # (16 * k, 2), (16 * k,)
        self._rays_per_transducer = len(self._ray_angles) // NUM_TRANSDUCERS
        self._reach_m = float(np.hypot(*MOUNTS_BODY_M.T).max()) + config.range_max_m

    @property
    def reach_m(self) -> float:
        """Largest distance from a robot's centre at which its rays can end."""
        return self._reach_m

    @property
    def cutoff_m(self) -> float:
        """Largest centre distance of a robot that a ray can hit."""
        return self._reach_m + self._radius_m

    def reset(self, scene: SensorScene, rng: np.random.Generator) -> None:
        """Take the episode's walls and footprint; noise is drawn from ``rng``."""
        self._wall_rows = scene.walls.reshape(-1, 4)
        self._corners = scene.corners_body
        self._rng = rng

    def measure(self, truth: SensorInput, readings: dict[str, Any]) -> np.ndarray:
        """Ranges ``(N, 16)`` of every transducer after the step (see :meth:`scan`)."""
        offsets, candidates, _ = truth.near
        return self.scan(
            truth.poses, offsets, candidates, self._wall_rows, self._corners, self._radius_m,
            self._rng,
        )  # fmt: skip

    def scan(
        self,
        poses: np.ndarray,
        offsets: np.ndarray,
        candidates: np.ndarray,
        wall_rows: np.ndarray,
        corners_body: np.ndarray,
        footprint_radius_m: float,
        rng: np.random.Generator,
    ) -> np.ndarray:
        """Ranges of every transducer of every robot, shape ``(N, 16)``, metres.

        Args:
            poses: ``(N, 3)`` rows ``(x, y, heading)``.
            offsets: ``(N + 1,)`` CSR offsets into ``candidates``.
            candidates: For each robot, the robots its rays may hit: the visible ones whose
                centre lies within :attr:`reach_m` plus their footprint radius.
            wall_rows: ``(W, 4)`` wall segments ``(ax, ay, bx, by)``.
            corners_body: ``(4, 2)`` footprint corners in the body frame.
            footprint_radius_m: Radius of the disc about the centre of rotation covering a
                footprint (lets rays skip robots cheaply).
            rng: Source of noise and dropout draws (only drawn from when they are enabled).
        """
        ranges = np.empty((len(poses), len(self._ray_angles)))
        cast_ring(
            poses,
            offsets,
            candidates,
            self._ray_mounts,
            self._ray_angles,
            wall_rows,
            corners_body,
            footprint_radius_m,
            self.config.range_max_m,
            ranges,
        )
        if self._rays_per_transducer > 1:
            ranges = ranges.reshape(len(poses), NUM_TRANSDUCERS, self._rays_per_transducer).min(2)
        return self._apply_noise(ranges, rng)

    def _apply_noise(self, ranges: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        config = self.config
        if config.noise_std_m > 0:
            ranges = ranges + rng.normal(0.0, config.noise_std_m, ranges.shape)
        if config.dropout_prob > 0:
            ranges = np.where(
                rng.random(ranges.shape) < config.dropout_prob, config.range_max_m, ranges
            )
        np.maximum(ranges, config.range_min_m, out=ranges)  # np.clip's arithmetic, in place
        return np.minimum(ranges, config.range_max_m, out=ranges)
