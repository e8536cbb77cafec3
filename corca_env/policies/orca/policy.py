"""ORCA as a decentralized policy: one instance per robot, acting from that robot's observation."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from corca_env.data_types import ObservationBatch, RobotObservation
from corca_env.policies.drive import check_drive, tracking_error_bound
from corca_env.policies.goal_seek import preferred_velocities, routed_velocities
from corca_env.policies.orca.lines import WallCache
from corca_env.policies.orca.params import OrcaParams
from corca_env.policies.orca.team import (
    SettingsTuple,
    TeamRows,
    TeamSettings,
    team_velocities_and_actions,
)
from corca_env.policies.orca.velocity import check_responsibility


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


class OrcaController:
    """ORCA towards the goal for ``n`` independent robots, one row each (a robot: a team of one).

    Each step, per robot and from its own row of the :class:`ObservationBatch` only: the
    preferred velocity from goal seeking (plus the optional perturbation, from that robot's own
    seeded generator), then ORCA's new velocity from the robot's own state, its perceived
    neighbours and the known walls, then the drive action — all rows in one compiled call
    (:func:`~corca_env.policies.orca.team.team_velocities_and_actions`).
    The ORCA radius is the robot's radius (or ``params.radius``) plus ``params.safety_margin_m``,
    plus the tracking-error margin on ``diff``. The wall obstacle set is rebuilt only when the
    known walls change.

    Args:
        params: ORCA settings.
    """

    def __init__(self, params: OrcaParams) -> None:
        self.params = params
        self._walls = WallCache()
        self._rngs: list[np.random.Generator] = []
        self._settings_key: tuple[str, float, bool] | None = None
        self._settings_value: SettingsTuple | None = None
        self.reset([0])  # deterministic until reset(seeds) reseeds it

    def reset(self, seeds: Sequence[int | None]) -> None:
        """One perturbation generator per row, seeded; forget the cached walls."""
        self._rngs = [np.random.default_rng(seed) for seed in seeds]
        self._walls.clear()

    def _speeds_and_radii(self, batch: ObservationBatch) -> tuple[np.ndarray, np.ndarray]:
        p = self.params
        n = len(batch.agents)
        max_speeds = np.full(n, p.max_speed) if p.max_speed is not None else batch.max_speeds_mps
        return max_speeds, planning_radius(p, batch.radii_m, max_speeds, batch.drive, batch.dt_s)

    def preferred_velocities(
        self, batch: ObservationBatch, rows: np.ndarray | None = None
    ) -> np.ndarray:
        """Goal-seeking preferred velocities ``(n, 2)``, perturbed when switched on.

        Args:
            batch: The robots' own observations.
            rows: Which generators the batch's rows use (``None``: all, in order).
        """
        return self._preferred(batch, rows, *self._speeds_and_radii(batch))

    def _preferred(
        self,
        batch: ObservationBatch,
        rows: np.ndarray | None,
        max_speeds: np.ndarray,
        radii: np.ndarray,
    ) -> np.ndarray:
        p = self.params
        pref = seek_velocities(
            p, batch.positions_world, batch.goals_world, max_speeds, radii, batch.radii_m,
            batch.walls, batch.walls_near,
        )  # fmt: skip
        if p.perturbation_mps > 0.0:
            order = range(len(pref)) if rows is None else rows
            for i, row in enumerate(order):
                rng = self._rngs[row]
                angle = rng.uniform(0.0, 2.0 * math.pi)
                pref[i] += rng.uniform(0.0, p.perturbation_mps) * np.array(
                    [math.cos(angle), math.sin(angle)]
                )
        return pref

    def velocities(
        self,
        batch: ObservationBatch,
        prefs: np.ndarray | None = None,
        shares: np.ndarray | None = None,
        rows: np.ndarray | None = None,
    ) -> np.ndarray:
        """ORCA's new world-frame velocities ``(n, 2)`` (before drive tracking).

        Args:
            batch: The robots' own observations.
            prefs: ``(n, 2)`` preferred velocities; ``None``: :meth:`preferred_velocities`.
            shares: ``(n, K)`` share of the avoidance per perceived neighbour (``None``: 0.5).
            rows: As in :meth:`preferred_velocities`.
        """
        return self._solve(batch, prefs, shares, rows)[0]

    def act(self, batch: ObservationBatch, rows: np.ndarray | None = None) -> np.ndarray:
        """Normalized actions ``(n, 2)``: :meth:`velocities`, tracked on the drive."""
        return self._solve(batch, None, None, rows)[1]

    def _solve(
        self,
        batch: ObservationBatch,
        prefs: np.ndarray | None,
        shares: np.ndarray | None,
        rows: np.ndarray | None,
    ) -> np.ndarray:
        """``(2, n, 2)``: the new velocities and their drive actions, in one compiled call."""
        p = self.params
        if prefs is None and p.perturbation_mps > 0.0:
            prefs = self.preferred_velocities(batch, rows)
        walls = batch.walls
        near = batch.walls_near
        if near is None:
            near = np.ones((len(batch.agents), len(walls)), dtype=bool)
        obstacles = self._walls.get(walls)
        count = batch.neighbors.shape[1]
        out = np.empty((2, len(batch.agents), 2))
        team_velocities_and_actions(
            self._rows(
                batch.positions_world, batch.velocities_world, batch.headings_rad,
                batch.goals_world, batch.radii_m, batch.max_speeds_mps,
                batch.max_turn_rates_radps, batch.max_turn_accels_radps2, batch.neighbors,
                batch.neighbor_counts, walls.reshape(-1, 4), near,
            ),
            _NO_PREFS if prefs is None else np.asarray(prefs, dtype=np.float64),
            np.empty((0, count)) if shares is None else np.asarray(shares, dtype=np.float64),
            obstacles.vertices,
            obstacles.links,
            self._settings(batch),
            out,
        )  # fmt: skip
        return out

    @staticmethod
    def _rows(*arrays: np.ndarray) -> tuple[np.ndarray, ...]:
        """The kernel's ``rows`` (:class:`TeamRows` order, as a plain tuple)."""
        return tuple(TeamRows(*arrays))

    def _settings(self, batch: ObservationBatch) -> SettingsTuple:
        """The kernel's settings for this batch's drive and step (kept while they stay)."""
        key = (batch.drive, batch.dt_s, len(batch.walls) > 0)
        if self._settings_value is None or key != self._settings_key:
            self._settings_key, self._settings_value = key, self._make_settings(batch).plain()
        return self._settings_value

    def _make_settings(self, batch: ObservationBatch) -> TeamSettings:
        check_drive(batch.drive)
        p = self.params
        extra = p.diff_extra_radius_m
        return TeamSettings(
            -1.0 if p.max_speed is None else float(p.max_speed),
            -1.0 if p.radius is None else float(p.radius),
            float(p.safety_margin_m),
            -1.0 if extra is None else float(extra),
            float(p.slowdown_dist_m),
            bool(p.route_around_walls and len(batch.walls) > 0),
            float(p.route_engage_m),
            float(p.neighbor_dist),
            int(p.max_neighbors),
            float(p.time_horizon),
            float(p.time_horizon_obst),
            float(batch.dt_s),
            batch.drive == "omni",
        )


_NO_PREFS = np.empty((0, 2))
"""Seek the goals (no preferred velocities given)."""


class OrcaPolicy:
    """Holonomic ORCA towards the goal, tracked on the robot's drive (:mod:`.drive`).

    An :class:`OrcaController` of one row fed a team of one
    (:meth:`~corca_env.data_types.ObservationBatch.of`), so it computes exactly what
    :class:`OrcaBatchPolicy` computes for that robot.

    Args:
        params: ORCA settings; defaults to :class:`OrcaParams`'s.
    """

    def __init__(self, params: OrcaParams | None = None) -> None:
        self.params = params if params is not None else OrcaParams()
        self._controller = OrcaController(self.params)

    def reset(self, seed: int | None = None) -> None:
        """Reseed the perturbation generator and forget the cached walls."""
        self._controller.reset([seed])

    def act(self, observation: RobotObservation) -> np.ndarray:
        """Normalized action, shape ``(2,)``, in ``[-1, 1]``."""
        return self._controller.act(ObservationBatch.of(observation))[0]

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

        Raises:
            ValueError: On a responsibility of the wrong shape or outside ``[0, 1]``.
        """
        batch = ObservationBatch.of(observation)
        prefs = None
        if pref_velocity is not None:
            prefs = np.asarray(pref_velocity, dtype=np.float64).reshape(1, 2)
        count = batch.neighbors.shape[1]
        shares = check_responsibility(responsibility, count).reshape(1, count)
        return self._controller.velocities(batch, prefs, shares)[0]

    def goal_velocity(self, observation: RobotObservation) -> np.ndarray:
        """Preferred velocity: full speed to the goal, slowing inside ``slowdown_dist_m``."""
        return self._controller.preferred_velocities(ObservationBatch.of(observation))[0]


class OrcaBatchPolicy:
    """ORCA for a whole team in one compiled call: one independent controller per row.

    Row ``i``'s velocity comes from row ``i`` of the :class:`ObservationBatch` alone (its own
    state, goal and perceived neighbours) through :class:`OrcaController`, so it equals what
    :class:`OrcaPolicy` computes for that robot. The walls are the known map; ORCA only uses
    edges within ``time_horizon_obst * max_speed + radius``, which lie within the robot's wall
    range whenever that range is larger (5 m against about 2 m by default).

    Args:
        params: ORCA settings; defaults to :class:`OrcaParams`'s.
    """

    def __init__(self, params: OrcaParams | None = None) -> None:
        self.params = params if params is not None else OrcaParams()
        self._controller = OrcaController(self.params)
        self._agents: tuple[str, ...] = ()
        self._rows: dict[str, int] = {}

    def reset(self, seeds: Mapping[str, int | None]) -> None:
        """One seeded perturbation generator per agent (used only when perturbation is on)."""
        self._agents = tuple(seeds)
        self._rows = {agent: i for i, agent in enumerate(self._agents)}
        self._controller.reset(list(seeds.values()))

    def act_batch(self, batch: ObservationBatch) -> np.ndarray:
        """Normalized actions ``(n, 2)``, row ``i`` for ``batch.agents[i]``."""
        rows = None
        if batch.agents != self._agents:
            rows = np.array([self._rows[a] for a in batch.agents], dtype=np.int64)
        return self._controller.act(batch, rows)
