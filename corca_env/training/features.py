"""A learned policy's input from one robot's observation, whatever the evaluation env's layout.

Shared by the ``sb3:PATH`` and ``rllib:PATH`` policies, and free of SB3, RLlib and torch. A
model is trained on one flat observation layout (neighbours, frame stacking, sensor ranges);
:func:`layout` records those facts at training time, and :class:`FlatFeatures` re-encodes the
structured observation with them when an evaluation env's own flat vector differs.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from corca_env.config import EnvConfig, ObservationConfig, PerceptionConfig, SonarConfig
from corca_env.data_types import RobotObservation
from corca_env.sim import encoding as obs_encoding


def layout(config: EnvConfig) -> dict[str, float | int]:
    """The facts of ``config`` that define the flat observation, to save with a model."""
    return {
        "neighbors": config.observation.neighbors,
        "frame_stack": config.observation.frame_stack,
        "sonar_range_max_m": config.sonar.range_max_m,
        "perception_range_m": config.perception.range_m,
    }


def layout_config(saved: Mapping[str, Any]) -> EnvConfig:
    """A single-frame :class:`EnvConfig` that encodes observations like the training env did."""
    return EnvConfig(
        sonar=SonarConfig(range_min_m=0.0, range_max_m=float(saved["sonar_range_max_m"])),
        perception=PerceptionConfig(range_m=float(saved["perception_range_m"])),
        observation=ObservationConfig(neighbors=int(saved["neighbors"])),
    )


def encode_frame(observation: RobotObservation, config: EnvConfig) -> np.ndarray:
    """One flat frame of ``observation`` as :func:`~corca_env.sim.encoding.encode_frames`."""
    pose = np.array([[*observation.position_world, observation.heading_rad]])
    table = observation.neighbors[None, :, :]
    return obs_encoding.encode_frames(
        config,
        observation.sonar_ranges_m[None, :],
        pose,
        observation.velocity_world[None, :],
        np.array([observation.turn_rate_radps]),
        observation.goal_world[None, :],
        np.array([observation.max_speed_mps]),
        np.array([observation.max_turn_rate_radps]),
        table,
        np.array([len(observation.neighbors)]),
    )[0]


class FlatFeatures:
    """One robot's model input: ``observation.flat`` when it has the model's size, else re-encoded.

    Args:
        size: The model's input size.
        saved: The :func:`layout` saved with the model (``None``: none was saved).
        owner: Names the policy in errors (``"sb3 policy"``).
    """

    def __init__(self, size: int, saved: Mapping[str, Any] | None, owner: str) -> None:
        self.size = size
        self.owner = owner
        self._config = layout_config(saved) if saved else None
        self._stack = int(saved["frame_stack"]) if saved else 1
        self._frames: np.ndarray | None = None

    def reset(self) -> None:
        """Forget stacked frames (a new episode)."""
        self._frames = None

    def __call__(self, observation: RobotObservation) -> np.ndarray:
        """The ``float32`` input vector for ``observation``, stacking frames when trained so."""
        flat = observation.flat
        if flat is not None and flat.size == self.size:
            return np.asarray(flat, dtype=np.float32)
        if self._config is None:
            raise ValueError(
                f"{self.owner}: the observation has {0 if flat is None else flat.size} entries, "
                f"the model expects {self.size} and saved no layout to re-encode it"
            )
        frame = encode_frame(observation, self._config)
        if self._frames is None:
            self._frames = np.tile(frame, self._stack)
        else:
            self._frames = np.concatenate((self._frames[frame.size :], frame))
        return np.asarray(self._frames, dtype=np.float32)
