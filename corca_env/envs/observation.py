"""The flat RL observation: its layout, its bounds and a vectorized encoder for all robots.

Per frame, in this order (all in the robot's body frame, all within ``[-1, 1]`` or ``[0, 1]``):

* ``sonar``: 16 ranges divided by the sonar's maximum range;
* ``goal``: distance to the goal divided by :data:`GOAL_SCALE_M` (capped at 1), then the
  cosine and sine of the goal bearing;
* ``odometry``: forward and sideways speed over the speed limit, turn rate over its limit;
* ``neighbors`` (``observation.neighbors`` slots, nearest first): relative position over the
  perception range, relative velocity over twice the speed limit, and a presence flag.

With ``frame_stack > 1`` the frames are concatenated, oldest first.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from corca_env.config import EnvConfig
from corca_env.sensors.sonar import NUM_TRANSDUCERS

GOAL_SCALE_M = 10.0
"""Goal distances beyond this read 1."""

NEIGHBOR_SLOT_SIZE = 5


def frame_size(config: EnvConfig) -> int:
    """Length of one observation frame."""
    return NUM_TRANSDUCERS + 3 + 3 + NEIGHBOR_SLOT_SIZE * config.observation.neighbors


def feature_names(config: EnvConfig) -> list[str]:
    """Names of the entries of one frame, in order."""
    names = [f"sonar_{i}" for i in range(NUM_TRANSDUCERS)]
    names += [
        "goal_distance",
        "goal_cos",
        "goal_sin",
        "speed_forward",
        "speed_sideways",
        "turn_rate",
    ]
    for k in range(config.observation.neighbors):
        names += [f"nb{k}_{f}" for f in ("px", "py", "vx", "vy", "present")]
    return names


def observation_space(config: EnvConfig) -> spaces.Box:
    """The flat ``float32`` Box of one agent's observation."""
    low = np.full(frame_size(config), -1.0, dtype=np.float32)
    low[:NUM_TRANSDUCERS] = 0.0
    low[NUM_TRANSDUCERS] = 0.0
    stacked = np.tile(low, config.observation.frame_stack)
    return spaces.Box(low=stacked, high=np.ones_like(stacked), dtype=np.float32)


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
    n = len(poses)
    heading = poses[:, 2]
    c, s = np.cos(heading), np.sin(heading)
    to_goal = goals - poses[:, :2]
    gx, gy = c * to_goal[:, 0] + s * to_goal[:, 1], -s * to_goal[:, 0] + c * to_goal[:, 1]
    dist = np.hypot(gx, gy)
    safe = np.where(dist > 1e-9, dist, 1.0)
    forward = (c * velocities[:, 0] + s * velocities[:, 1]) / max_speeds
    sideways = (-s * velocities[:, 0] + c * velocities[:, 1]) / max_speeds
    parts = [
        sonar_m / config.sonar.range_max_m,
        np.column_stack(
            (
                np.minimum(dist / GOAL_SCALE_M, 1.0),
                np.where(dist > 1e-9, gx / safe, 1.0),
                np.where(dist > 1e-9, gy / safe, 0.0),
                forward,
                sideways,
                turn_rates / max_turn_rates,
            )
        ),
    ]
    k = config.observation.neighbors
    if k:
        slots = np.zeros((n, k, NEIGHBOR_SLOT_SIZE))
        m = min(k, neighbor_table.shape[1])
        table = neighbor_table[:, :m]
        rel_v = table[..., 2:4] - velocities[:, None, :]
        cb, sb = c[:, None], s[:, None]
        slots[:, :m, 0] = (cb * table[..., 0] + sb * table[..., 1]) / config.perception.range_m
        slots[:, :m, 1] = (-sb * table[..., 0] + cb * table[..., 1]) / config.perception.range_m
        slots[:, :m, 2] = (cb * rel_v[..., 0] + sb * rel_v[..., 1]) / (2 * max_speeds[:, None])
        slots[:, :m, 3] = (-sb * rel_v[..., 0] + cb * rel_v[..., 1]) / (2 * max_speeds[:, None])
        slots[:, :m, 4] = 1.0
        slots[np.arange(k)[None, :] >= neighbor_counts[:, None]] = 0.0
        parts.append(slots.reshape(n, -1))
    frame = np.concatenate(parts, axis=1)
    return np.clip(frame, -1.0, 1.0).astype(np.float32)
