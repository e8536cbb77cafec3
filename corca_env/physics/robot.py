"""Pioneer 3-AT footprint and drive model, vectorized over all robots.

The body frame has its origin at the centre of rotation, x forward and y left. Drive commands
are set-points that the robot tracks under its acceleration bounds; they are never teleports.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from corca_env.config import RobotConfig


def footprint_corners(robot: RobotConfig) -> np.ndarray:
    """Corners of the footprint box in the body frame, CCW, shape ``(4, 2)``."""
    half_l, half_w = robot.length_m / 2, robot.width_m / 2
    cx = robot.footprint_offset_m
    return np.array(
        [
            [cx - half_l, -half_w],
            [cx + half_l, -half_w],
            [cx + half_l, half_w],
            [cx - half_l, half_w],
        ]
    )


def footprint_segments(corners_body: np.ndarray, poses: np.ndarray) -> np.ndarray:
    """Edges of every footprint in the world frame, ``(N * 4, 4)`` rows ``(ax, ay, bx, by)``.

    Args:
        corners_body: Footprint corners, ``(4, 2)``.
        poses: ``(N, 3)`` rows ``(x, y, heading)``.
    """
    c, s = np.cos(poses[:, 2:3]), np.sin(poses[:, 2:3])
    x = poses[:, 0:1] + c * corners_body[None, :, 0] - s * corners_body[None, :, 1]
    y = poses[:, 1:2] + s * corners_body[None, :, 0] + c * corners_body[None, :, 1]
    ends = np.stack((x, y), axis=-1)  # (N, 4, 2)
    return np.concatenate((ends, np.roll(ends, -1, axis=1)), axis=-1).reshape(-1, 4)


@dataclass(frozen=True)
class DriveLimits:
    """Per-robot limits in SI units, arrays of shape ``(N,)``."""

    max_speed_mps: np.ndarray
    max_turn_rate_radps: np.ndarray
    max_accel_mps2: np.ndarray
    max_turn_accel_radps2: np.ndarray

    @classmethod
    def from_config(cls, robot: RobotConfig, max_speeds_mps: np.ndarray) -> DriveLimits:
        """Limits for robots sharing ``robot`` but with individual speed caps."""
        n = len(max_speeds_mps)
        return cls(
            max_speed_mps=np.minimum(np.asarray(max_speeds_mps, float), robot.max_speed_mps),
            max_turn_rate_radps=np.full(n, math.radians(robot.max_turn_rate_dps)),
            max_accel_mps2=np.full(n, robot.max_accel_mps2),
            max_turn_accel_radps2=np.full(n, math.radians(robot.max_turn_accel_dps2)),
        )


def actions_to_setpoints(actions: np.ndarray, drive: str, limits: DriveLimits) -> np.ndarray:
    """Map normalized actions in ``[-1, 1]^2`` to drive set-points, shape ``(N, 2)``.

    ``diff``: ``(v, w)`` = ``(a0 * max_speed, a1 * max_turn_rate)``. ``omni``: body-frame
    ``(vx, vy)`` = ``a * max_speed`` with the norm capped at ``max_speed``. Actions are clipped to
    the box first.
    """
    out = np.empty((len(actions), 2))
    _setpoints(
        np.ascontiguousarray(actions, dtype=np.float64),
        drive == "diff",
        limits.max_speed_mps,
        limits.max_turn_rate_radps,
        out,
    )
    return out


@numba.njit(cache=True)
def _setpoints(
    actions: np.ndarray,
    diff: bool,
    max_speeds: np.ndarray,
    max_turn_rates: np.ndarray,
    out: np.ndarray,
) -> None:
    """Compiled body of :func:`actions_to_setpoints`, into ``out``."""
    for i in range(actions.shape[0]):
        a0 = min(max(actions[i, 0], -1.0), 1.0)
        a1 = min(max(actions[i, 1], -1.0), 1.0)
        if diff:
            out[i, 0], out[i, 1] = a0 * max_speeds[i], a1 * max_turn_rates[i]
        else:
            norm = max(math.sqrt(a0 * a0 + a1 * a1), 1.0)
            out[i, 0], out[i, 1] = a0 / norm * max_speeds[i], a1 / norm * max_speeds[i]


@numba.njit(cache=True)
def track_setpoints(
    states: np.ndarray,
    setpoints: np.ndarray,
    omni: bool,
    limits: np.ndarray,
    dt_s: float,
    out: np.ndarray,
) -> None:
    """One substep of set-point tracking under the acceleration bounds, written into ``out``.

    On ``diff`` the new velocity is along the heading (a skid-steer robot cannot move sideways, so
    any sideways velocity a contact caused is removed); on ``omni`` the turn rate decays to zero.

    Args:
        states: ``(N, 6)`` rows ``(heading, x, y, vx, vy, w)`` (the pymunk batch layout).
        setpoints: ``(N, 2)`` from :func:`actions_to_setpoints`.
        omni: True for the holonomic drive.
        limits: ``(N, 2)`` rows ``(max_accel_mps2, max_turn_accel_radps2)``.
        dt_s: Substep length.
        out: ``(rows >= N, 3)`` rows ``(vx, vy, w)`` to write.
    """
    for i in range(setpoints.shape[0]):
        c, s = np.cos(states[i, 0]), np.sin(states[i, 0])
        vx, vy, w = states[i, 3], states[i, 4], states[i, 5]
        dv_max = limits[i, 0] * dt_s
        dw_max = limits[i, 1] * dt_s
        if omni:
            tx = c * setpoints[i, 0] - s * setpoints[i, 1]
            ty = s * setpoints[i, 0] + c * setpoints[i, 1]
            dx, dy = tx - vx, ty - vy
            norm = np.sqrt(dx * dx + dy * dy)
            scale = 1.0 if norm <= dv_max else dv_max / norm
            out[i, 0] = vx + dx * scale
            out[i, 1] = vy + dy * scale
            out[i, 2] = w - min(max(w, -dw_max), dw_max)
        else:
            forward = c * vx + s * vy
            v = forward + min(max(setpoints[i, 0] - forward, -dv_max), dv_max)
            out[i, 0] = v * c
            out[i, 1] = v * s
            out[i, 2] = w + min(max(setpoints[i, 1] - w, -dw_max), dw_max)


@numba.njit(cache=True)
def split_states(
    states: np.ndarray, poses: np.ndarray, velocities: np.ndarray, turn_rates: np.ndarray
) -> None:
    """Split ``(N, 6)`` batch rows ``(heading, x, y, vx, vy, w)`` into the three output arrays.

    Poses get ``(x, y, heading)``, velocities ``(vx, vy)``, turn rates ``w``.
    """
    for i in range(states.shape[0]):
        poses[i, 0], poses[i, 1], poses[i, 2] = states[i, 1], states[i, 2], states[i, 0]
        velocities[i, 0], velocities[i, 1] = states[i, 3], states[i, 4]
        turn_rates[i] = states[i, 5]
