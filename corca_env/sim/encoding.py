"""The flat RL observation: its layout, its bounds and a vectorized encoder for all robots.

Per frame, in this order (all in the robot's body frame, all within ``[-1, 1]`` or ``[0, 1]``):

* ``sonar``: 16 ranges divided by the sonar's maximum range;
* ``goal``: distance to the goal divided by :data:`GOAL_SCALE_M` (capped at 1), then the
  cosine and sine of the goal bearing;
* ``odometry``: forward and sideways speed over the speed limit, turn rate over its limit;
* ``neighbors`` (``observation.neighbors`` slots, nearest first): relative position over the
  perception range, relative velocity over twice the speed limit, and a presence flag.

With ``frame_stack > 1`` the frames are concatenated, oldest first. :data:`LAYOUT` is the one
table of this layout: size, names and bounds follow from it, and the encoder writes its blocks in
its order.
"""

from __future__ import annotations

import functools

import numba
import numpy as np

from corca_env.config import EnvConfig
from corca_env.sensors.sonar import NUM_TRANSDUCERS

GOAL_SCALE_M = 10.0
"""Goal distances beyond this read 1."""

LAYOUT: tuple[tuple[str, tuple[tuple[str, float], ...]], ...] = (
    ("sonar", tuple((f"sonar_{i}", 0.0) for i in range(NUM_TRANSDUCERS))),
    ("goal", (("goal_distance", 0.0), ("goal_cos", -1.0), ("goal_sin", -1.0))),
    ("odometry", (("speed_forward", -1.0), ("speed_sideways", -1.0), ("turn_rate", -1.0))),
    ("neighbor", (("px", -1.0), ("py", -1.0), ("vx", -1.0), ("vy", -1.0), ("present", 0.0))),
)
"""Blocks of a frame in order, each ``(block, ((feature, lower bound), ...))``; every upper
bound is 1. The ``neighbor`` block repeats once per ``observation.neighbors`` slot."""

NEIGHBOR_SLOT_SIZE = len(LAYOUT[-1][1])


def _features(config: EnvConfig) -> list[tuple[str, float]]:
    """``(name, lower bound)`` of every entry of one frame, in order."""
    out: list[tuple[str, float]] = []
    for block, features in LAYOUT:
        if block != "neighbor":
            out += features
            continue
        for k in range(config.observation.neighbors):
            out += [(f"nb{k}_{name}", low) for name, low in features]
    return out


def frame_size(config: EnvConfig) -> int:
    """Length of one observation frame."""
    return _frame_size(config.observation.neighbors)


@functools.cache
def _frame_size(neighbors: int) -> int:
    """Length of one frame with ``neighbors`` slots (computed once: the encoder asks each step)."""
    fixed = sum(len(features) for block, features in LAYOUT if block != "neighbor")
    return fixed + neighbors * NEIGHBOR_SLOT_SIZE


def feature_names(config: EnvConfig) -> list[str]:
    """Names of the entries of one frame, in order."""
    return [name for name, _ in _features(config)]


def bounds(config: EnvConfig) -> tuple[np.ndarray, np.ndarray]:
    """``(low, high)`` ``float32`` bounds of a whole (stacked) observation."""
    low = np.array([low for _, low in _features(config)], dtype=np.float32)
    stacked = np.tile(low, config.observation.frame_stack)
    return stacked, np.ones_like(stacked)


def encode_frames(
    config: EnvConfig,
    sonar_m: np.ndarray,
    poses: np.ndarray,
    velocities: np.ndarray,
    turn_rates: np.ndarray,
    goals: np.ndarray,
    max_speeds: np.ndarray,
    max_turn_rates: np.ndarray,
    neighbor_table: np.ndarray,
    neighbor_counts: np.ndarray,
) -> np.ndarray:
    """One frame for every robot, ``(N, frame_size)`` ``float32``, clipped to the space."""
    out = np.empty((len(poses), frame_size(config)), dtype=np.float32)
    _encode(
        (sonar_m, poses, velocities, turn_rates, goals, max_speeds, max_turn_rates),
        (neighbor_table, neighbor_counts),
        (config.sonar.range_max_m, config.perception.range_m, config.observation.neighbors),
        out,
    )
    return out


@numba.njit(cache=True)
def _clip1(value: float) -> float:
    return min(max(value, -1.0), 1.0)


@numba.njit(cache=True)
def _encode(
    robots: tuple[np.ndarray, ...],
    neighbors: tuple[np.ndarray, np.ndarray],
    scales: tuple[float, float, int],
    out: np.ndarray,
) -> None:
    """Write every robot's frame into ``out`` (layout in the module docstring).

    ``robots`` is ``(sonar_m, poses, velocities, turn_rates, goals, max_speeds,
    max_turn_rates)``, ``neighbors`` the perceived ``(table, counts)``, ``scales``
    ``(sonar range, perception range, neighbour slots)``: plain tuples, which numba reads in C.
    """
    sonar_m, poses, velocities, turn_rates, goals, max_speeds, max_turn_rates = robots
    table, counts = neighbors
    sonar_range_m, perception_range_m, slots = scales
    sonar_count = sonar_m.shape[1]
    for i in range(poses.shape[0]):
        c, s = np.cos(poses[i, 2]), np.sin(poses[i, 2])
        for k in range(sonar_count):
            out[i, k] = min(sonar_m[i, k] / sonar_range_m, 1.0)
        dx, dy = goals[i, 0] - poses[i, 0], goals[i, 1] - poses[i, 1]
        gx, gy = c * dx + s * dy, -s * dx + c * dy
        dist = np.sqrt(gx * gx + gy * gy)
        j = sonar_count
        out[i, j] = min(dist / GOAL_SCALE_M, 1.0)
        out[i, j + 1] = gx / dist if dist > 1e-9 else 1.0
        out[i, j + 2] = gy / dist if dist > 1e-9 else 0.0
        vx, vy = velocities[i, 0], velocities[i, 1]
        out[i, j + 3] = _clip1((c * vx + s * vy) / max_speeds[i])
        out[i, j + 4] = _clip1((-s * vx + c * vy) / max_speeds[i])
        out[i, j + 5] = _clip1(turn_rates[i] / max_turn_rates[i])
        j += 6
        for k in range(slots):
            base = j + NEIGHBOR_SLOT_SIZE * k
            if k >= counts[i]:
                for f in range(NEIGHBOR_SLOT_SIZE):
                    out[i, base + f] = 0.0
                continue
            px, py = table[i, k, 0], table[i, k, 1]
            rvx, rvy = table[i, k, 2] - vx, table[i, k, 3] - vy
            out[i, base] = _clip1((c * px + s * py) / perception_range_m)
            out[i, base + 1] = _clip1((-s * px + c * py) / perception_range_m)
            out[i, base + 2] = _clip1((c * rvx + s * rvy) / (2 * max_speeds[i]))
            out[i, base + 3] = _clip1((-s * rvx + c * rvy) / (2 * max_speeds[i]))
            out[i, base + 4] = 1.0
