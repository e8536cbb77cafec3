"""A read-only snapshot of an episode after a step: what rendering and inspection read."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Frame:
    """The world as it stands, for drawing and inspection (the simulator's truth: never a policy's).

    Attributes:
        time_s: Simulated time.
        poses: ``(N, 3)`` rows ``(x, y, heading)``.
        velocities: ``(N, 2)`` world-frame velocities.
        goals: ``(N, 2)`` current goals.
        active: ``(N,)`` robots still in the world.
        parked: ``(N,)`` robots parked at their final goal.
        sonar_m: ``(N, 16)`` the step's sonar ranges.
        sonar_range_max_m: Range that a transducer reads when nothing echoes.
        walls: ``(W, 2, 2)`` wall segments.
        bounds: ``(xmin, ymin, xmax, ymax)`` of the area to draw.
        corners_body: ``(4, 2)`` footprint corners in the body frame.
    """

    time_s: float
    poses: np.ndarray
    velocities: np.ndarray
    goals: np.ndarray
    active: np.ndarray
    parked: np.ndarray
    sonar_m: np.ndarray
    sonar_range_max_m: float
    walls: np.ndarray
    bounds: tuple[float, float, float, float]
    corners_body: np.ndarray
