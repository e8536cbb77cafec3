"""The policy interface every controller implements, scripted or learned.

A policy instance acts for one robot from that robot's own :class:`RobotObservation` and returns
the env's normalized action in ``[-1, 1]^2`` (``(v, w)`` on ``diff``, body-frame ``(vx, vy)`` on
``omni``, both scaled by the robot's limits). One instance per robot keeps policies decentralized.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from corca_env.data_types import RobotObservation


@runtime_checkable
class Policy(Protocol):
    """Acts for one robot from its own observation."""

    def reset(self, seed: int | None = None) -> None:
        """Clear internal state at the start of an episode; seed any random draw."""
        ...

    def act(self, observation: RobotObservation) -> np.ndarray:
        """Return the normalized action, shape ``(2,)``, for this robot."""
        ...
