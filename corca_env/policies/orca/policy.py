"""ORCA as a decentralized policy: one instance per robot, acting from that robot's observation."""

from __future__ import annotations

import math

import numpy as np

from corca_env.data_types import RobotObservation
from corca_env.policies.drive import tracking_error_bound, velocity_to_action
from corca_env.policies.goal_seek import preferred_velocity
from corca_env.policies.orca.lines import ObstacleSet
from corca_env.policies.orca.params import OrcaParams
from corca_env.policies.orca.velocity import compute_velocity


class OrcaPolicy:
    """Holonomic ORCA towards the goal, tracked on the robot's drive (:mod:`.drive`).

    Each step: preferred velocity from goal seeking (plus the optional seeded perturbation),
    ORCA's new velocity from the robot's own state, its perceived neighbours and the known wall
    segments, then the drive action. The ORCA radius is the robot's radius (or
    ``params.radius``) plus ``params.safety_margin_m``, plus the tracking-error margin on
    ``diff``. The wall obstacle set is rebuilt only when the observed walls change.

    Args:
        params: ORCA settings; defaults to :class:`OrcaParams`'s.
    """

    def __init__(self, params: OrcaParams | None = None) -> None:
        self.params = params if params is not None else OrcaParams()
        self._rng = np.random.default_rng()
        self._walls: np.ndarray | None = None
        self._obstacles = ObstacleSet.from_segments(np.zeros((0, 2, 2)))

    def reset(self, seed: int | None = None) -> None:
        """Reseed the perturbation generator and forget the cached walls."""
        self._rng = np.random.default_rng(seed)
        self._walls = None

    def act(self, observation: RobotObservation) -> np.ndarray:
        """Normalized action, shape ``(2,)``, in ``[-1, 1]``."""
        velocity = self.desired_velocity(observation)
        return velocity_to_action(velocity, observation)

    def desired_velocity(
        self,
        observation: RobotObservation,
        pref_velocity: np.ndarray | None = None,
        responsibility: np.ndarray | None = None,
    ) -> np.ndarray:
        """ORCA's new world-frame velocity for this robot (before drive tracking).

        Args:
            observation: This robot's own observation.
            pref_velocity: Preferred velocity; ``None`` seeks the goal (plus the perturbation).
            responsibility: Share of the avoidance per perceived neighbour (``None``: 0.5 each).
        """
        p = self.params
        max_speed = p.max_speed if p.max_speed is not None else observation.max_speed_mps
        radius = (p.radius if p.radius is not None else observation.radius_m) + p.safety_margin_m
        if observation.drive == "diff":
            extra = p.diff_extra_radius_m
            if extra is None:
                extra = tracking_error_bound(max_speed, observation.dt_s)
            radius += extra
        position = np.asarray(observation.position_world, dtype=np.float64)
        if pref_velocity is not None:
            pref = np.asarray(pref_velocity, dtype=np.float64)
        else:
            pref = self.goal_velocity(observation)
        neighbors = np.array(observation.neighbors, dtype=np.float64).reshape(-1, 5)
        neighbors[:, :2] += position
        return compute_velocity(
            position,
            observation.velocity_world,
            pref,
            radius,
            max_speed,
            neighbors,
            self._obstacle_set(observation.walls),
            p,
            observation.dt_s,
            responsibility=responsibility,
        )

    def goal_velocity(self, observation: RobotObservation) -> np.ndarray:
        """Preferred velocity: full speed to the goal, slowing inside ``slowdown_dist_m``."""
        p = self.params
        max_speed = p.max_speed if p.max_speed is not None else observation.max_speed_mps
        position = np.asarray(observation.position_world, dtype=np.float64)
        pref = preferred_velocity(position, observation.goal_world, max_speed, p.slowdown_dist_m)
        if p.perturbation_mps > 0.0:
            angle = self._rng.uniform(0.0, 2.0 * math.pi)
            pref += self._rng.uniform(0.0, p.perturbation_mps) * np.array(
                [math.cos(angle), math.sin(angle)]
            )
        return pref

    def _obstacle_set(self, walls: np.ndarray) -> ObstacleSet:
        """The cached obstacle set, rebuilt when the wall array is new and differs in value."""
        if walls is not self._walls and not (
            self._walls is not None and np.array_equal(walls, self._walls)
        ):
            self._obstacles = ObstacleSet.from_segments(walls)
        self._walls = walls
        return self._obstacles
