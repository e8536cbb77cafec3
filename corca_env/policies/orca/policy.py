"""ORCA as a decentralized policy: one instance per robot, acting from that robot's observation."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from corca_env.data_types import ObservationBatch, RobotObservation
from corca_env.policies.drive import (
    tracking_error_bound,
    velocities_to_actions,
    velocity_to_action,
)
from corca_env.policies.goal_seek import preferred_velocities, routed_velocities
from corca_env.policies.orca.lines import WallCache
from corca_env.policies.orca.params import OrcaParams
from corca_env.policies.orca.velocity import compute_new_velocities, compute_velocity


def planning_radius(
    params: OrcaParams, radii: np.ndarray, max_speeds: np.ndarray, drive: str, dt_s: float
) -> np.ndarray:
    """The disc radius ORCA plans with: own radius + safety margin (+ tracking margin on diff)."""
    base = np.full_like(radii, params.radius) if params.radius is not None else radii
    radius = base + params.safety_margin_m
    if drive == "diff":
        extra = params.diff_extra_radius_m
        radius = radius + (tracking_error_bound(max_speeds, dt_s) if extra is None else extra)
    return np.asarray(radius)


def seek_velocities(
    params: OrcaParams,
    positions: np.ndarray,
    goals: np.ndarray,
    max_speeds: np.ndarray,
    planning_radii: np.ndarray,
    radii_m: np.ndarray,
    walls: np.ndarray,
    walls_near: np.ndarray | None = None,
) -> np.ndarray:
    """Goal-seeking preferred velocities ``(n, 2)``, routed around wall ends when switched on.

    Route nodes lie one ORCA radius beyond the wall ends; a segment is in view when it keeps
    the robot's own radius from the walls; routing starts within ``route_engage_m`` of the ORCA
    radius from a wall (:mod:`corca_env.policies.routing`).

    Args:
        params: ORCA settings (``slowdown_dist_m``, ``route_around_walls``).
        positions: ``(n, 2)``.
        goals: ``(n, 2)``.
        max_speeds: ``(n,)`` cruise speeds.
        planning_radii: ``(n,)`` ORCA radii.
        radii_m: ``(n,)`` robot radii.
        walls: ``(W, 2, 2)`` known walls.
        walls_near: ``(n, W)`` bool, the walls each robot knows of (``None``: all).
    """
    if not params.route_around_walls or len(walls) == 0:
        return preferred_velocities(positions, goals, max_speeds, params.slowdown_dist_m)
    near = np.ones((len(positions), len(walls)), dtype=bool) if walls_near is None else walls_near
    return routed_velocities(
        positions, goals, max_speeds, params.slowdown_dist_m, walls, near, planning_radii, radii_m,
        params.route_engage_m,
    )  # fmt: skip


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
        self._rng = np.random.default_rng(0)  # deterministic until reset(seed) reseeds it
        self._walls = WallCache()

    def reset(self, seed: int | None = None) -> None:
        """Reseed the perturbation generator and forget the cached walls."""
        self._rng = np.random.default_rng(seed)
        self._walls.clear()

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
        radius = float(
            planning_radius(
                p, np.array([observation.radius_m]), np.array([max_speed]), observation.drive,
                observation.dt_s,
            )[0]
        )  # fmt: skip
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
            self._walls.get(observation.walls),
            p,
            observation.dt_s,
            responsibility=responsibility,
        )

    def goal_velocity(self, observation: RobotObservation) -> np.ndarray:
        """Preferred velocity: full speed to the goal, slowing inside ``slowdown_dist_m``."""
        p = self.params
        max_speed = p.max_speed if p.max_speed is not None else observation.max_speed_mps
        radius = np.array([observation.radius_m])
        speeds = np.array([max_speed])
        pref = seek_velocities(
            p,
            np.asarray(observation.position_world, dtype=np.float64).reshape(1, 2),
            np.asarray(observation.goal_world, dtype=np.float64).reshape(1, 2),
            speeds,
            planning_radius(p, radius, speeds, observation.drive, observation.dt_s),
            radius,
            observation.walls,
        )[0]
        if p.perturbation_mps > 0.0:
            angle = self._rng.uniform(0.0, 2.0 * math.pi)
            pref += self._rng.uniform(0.0, p.perturbation_mps) * np.array(
                [math.cos(angle), math.sin(angle)]
            )
        return pref


class OrcaBatchPolicy:
    """ORCA for a whole team in one compiled call: one independent controller per row.

    Row ``i``'s velocity comes from row ``i`` of the :class:`ObservationBatch` alone (its own
    state, goal and perceived neighbours) through
    :func:`~corca_env.policies.orca.velocity.compute_new_velocities`, so it equals what
    :class:`OrcaPolicy` computes for that robot. The walls are the known map; ORCA only uses
    edges within ``time_horizon_obst * max_speed + radius``, which lie within the robot's wall
    range whenever that range is larger (5 m against about 2 m by default).

    Args:
        params: ORCA settings; defaults to :class:`OrcaParams`'s.
    """

    def __init__(self, params: OrcaParams | None = None) -> None:
        self.params = params if params is not None else OrcaParams()
        self._singles: dict[str, OrcaPolicy] = {}
        self._walls = WallCache()

    def reset(self, seeds: Mapping[str, int | None]) -> None:
        """One seeded perturbation generator per agent (used only when perturbation is on)."""
        self._singles = {agent: OrcaPolicy(self.params) for agent in seeds}
        for agent, seed in seeds.items():
            self._singles[agent].reset(seed)
        self._walls.clear()

    def act_batch(self, batch: ObservationBatch) -> np.ndarray:
        """Normalized actions ``(n, 2)``, row ``i`` for ``batch.agents[i]``."""
        p = self.params
        n = len(batch.agents)
        max_speeds = np.full(n, p.max_speed) if p.max_speed is not None else batch.max_speeds_mps
        radii = planning_radius(p, batch.radii_m, max_speeds, batch.drive, batch.dt_s)
        if p.perturbation_mps > 0.0:
            pref = np.stack(
                [self._singles[a].goal_velocity(batch.row(i)) for i, a in enumerate(batch.agents)]
            )
        else:
            pref = seek_velocities(
                p, batch.positions_world, batch.goals_world, max_speeds, radii, batch.radii_m,
                batch.walls, batch.walls_near,
            )  # fmt: skip
        states = np.column_stack(
            (batch.positions_world, batch.velocities_world, pref, radii, max_speeds)
        )
        neighbors = batch.neighbors.copy()
        neighbors[:, :, :2] += batch.positions_world[:, None, :]
        obstacles = self._walls.get(batch.walls)
        velocities = compute_new_velocities(
            states,
            neighbors,
            batch.neighbor_counts,
            np.full(neighbors.shape[:2], 0.5),
            obstacles.vertices,
            obstacles.links,
            p.neighbor_dist,
            p.max_neighbors,
            p.time_horizon,
            p.time_horizon_obst,
            batch.dt_s,
        )
        return velocities_to_actions(
            velocities,
            batch.headings_rad,
            batch.max_speeds_mps,
            batch.max_turn_rates_radps,
            batch.max_turn_accels_radps2,
            batch.dt_s,
            batch.drive,
        )
