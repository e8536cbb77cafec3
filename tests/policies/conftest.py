"""Shared helpers for policy tests: a RobotObservation with sensible defaults."""

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from corca_env.data_types import RobotObservation
from corca_env.sensors.sonar import MOUNT_POSES_BODY


def observation(**overrides: Any) -> RobotObservation:
    values: dict[str, Any] = {
        "time_s": 0.0,
        "position_world": np.zeros(2),
        "heading_rad": 0.0,
        "velocity_world": np.zeros(2),
        "turn_rate_radps": 0.0,
        "goal_world": np.array([5.0, 0.0]),
        "at_goal": False,
        "sonar_ranges_m": np.full(16, 5.0),
        "sonar_mounts_body": MOUNT_POSES_BODY,
        "neighbors": np.zeros((0, 5)),
        "walls": np.zeros((0, 2, 2)),
        "radius_m": 0.402,
        "footprint_body_m": np.array([-0.313, 0.313, -0.2525, 0.2525]),
        "max_speed_mps": 0.7,
        "max_turn_rate_radps": 4.0,
        "max_accel_mps2": 0.5,
        "max_turn_accel_radps2": np.inf,  # no angular lag unless a test sets one
        "drive": "omni",
        "dt_s": 0.1,
    }
    values.update(overrides)
    return RobotObservation(**values)


@pytest.fixture
def make_observation() -> Callable[..., RobotObservation]:
    return observation
