"""C-ORCA as a decentralized policy: one instance per robot, or a compiled team of them."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from corca_env.data_types import ObservationBatch, RobotObservation
from corca_env.policies.corca.close_quarters import guard_brakes, guard_turns
from corca_env.policies.corca.params import CorcaParams
from corca_env.policies.corca.planning import corca_velocities
from corca_env.policies.corca.rules import constants, flags
from corca_env.policies.drive import velocities_to_actions, velocity_to_action
from corca_env.policies.orca.lines import WallCache
from corca_env.policies.orca.policy import planning_radius, seek_velocities


def squeeze_margins(
    params: CorcaParams, radii_m: np.ndarray, max_speeds: np.ndarray, drive: str, dt_s: float
) -> tuple[np.ndarray, np.ndarray]:
    """ORCA radii ``(n,)`` at the squeeze speed, and the robot clearance ``(n,)`` shed meanwhile.

    The squeeze keeps only the margins that speed needs. On ``diff`` that is the tracking
    margin (speed x control step, :func:`~corca_env.policies.drive.tracking_error_bound`); the
    safety margin and the robot clearance stay (shedding them too was tried: robot contacts in
    the corridor, a robot trapped between parked ones in overtaking). On ``omni``, which does
    not turn, the safety margin and the robot clearance scale with the speed limit, so a robot
    at 0.2 of 0.7 m/s keeps 2/7 of each: two P3-ATs passing in a corridor 2 m wide then have
    0.19 m to spare instead of the full-speed discs' 0.048 m, a gap ORCA rarely finds.
    """
    o = params.orca
    speeds = np.minimum(max_speeds, params.thresholds.squeeze_speed_mps)
    radii = planning_radius(o, radii_m, speeds, drive, dt_s)
    cuts = np.zeros(len(radii_m))
    if drive == "omni":
        kept = np.divide(speeds, max_speeds, out=np.ones_like(speeds), where=max_speeds > 0)
        shed = 1.0 - kept
        radii = radii - o.safety_margin_m * shed
        cuts = params.thresholds.robot_clearance_m * shed
    return np.asarray(radii), cuts


def guard_close_quarters(
    params: CorcaParams,
    actions: np.ndarray,
    velocities: np.ndarray,
    headings: np.ndarray,
    turn_rates: np.ndarray,
    accels: np.ndarray,
    turn_accels: np.ndarray,
    max_speeds: np.ndarray,
    max_turn_rates: np.ndarray,
    neighbors: np.ndarray,
    counts: np.ndarray,
    footprints: np.ndarray,
    dt_s: float,
) -> np.ndarray:
    """``diff`` actions ``(n, 2)`` through the switched-on guards of :mod:`.close_quarters`.

    The turn guard first (it may replace a turn by a move along the axis), then the brake guard
    (which caps that move too). Arguments as in :func:`.close_quarters.guard_turns` and
    :func:`.close_quarters.guard_brakes`.
    """
    rules = params.rules
    if rules.turn_guard:
        actions = guard_turns(
            actions, velocities, headings, turn_rates, turn_accels, max_speeds, max_turn_rates,
            neighbors, counts, footprints, dt_s,
        )  # fmt: skip
    if rules.brake_guard:
        actions = guard_brakes(
            actions, headings, max_speeds, accels, neighbors, counts, footprints, dt_s
        )
    return actions


class CorcaController:
    """ORCA towards the goal with traffic-rule priorities, for ``n`` independent robots.

    Each step, per robot and from that robot's inputs only: classify the neighbours, set the
    per-pair shares (right priority, overtaking), shape the preferred velocity (keep-left lane,
    overtaking lane change, left turn), solve ORCA with those shares (slower, with the smaller
    margin, where it stops short: squeeze) (:mod:`.planning`, :mod:`.rules`), then advance
    deadlock recovery. The rule state (lane; block, yield and squeeze timers) is one row per
    robot, cleared by :meth:`reset`.

    Args:
        params: C-ORCA settings.
    """

    def __init__(self, params: CorcaParams) -> None:
        self.params = params
        self._flags = flags(params.rules)
        self._constants = constants(params.thresholds)
        o = params.orca
        self._orca = (
            float(o.neighbor_dist), int(o.max_neighbors), float(o.time_horizon),
            float(o.time_horizon_obst),
        )  # fmt: skip
        self._walls = WallCache()
        self.reset(0)

    def reset(self, count: int) -> None:
        """Fresh rule state for ``count`` robots (C-ORCA draws no random numbers)."""
        self.lanes = np.zeros((count, 4))
        self.has_lane = np.zeros(count, dtype=bool)
        self.timers = np.zeros((count, 3))
        self.yield_dirs = np.zeros((count, 2))
        self._walls.clear()

    def velocities(
        self,
        positions: np.ndarray,
        velocities: np.ndarray,
        goals: np.ndarray,
        headings: np.ndarray,
        at_goal: np.ndarray,
        neighbors: np.ndarray,
        counts: np.ndarray,
        walls: np.ndarray,
        radii_m: np.ndarray,
        max_speeds_mps: np.ndarray,
        drive: str,
        dt_s: float,
        rows: np.ndarray | None = None,
        walls_near: np.ndarray | None = None,
    ) -> np.ndarray:
        """New world-frame velocities ``(n, 2)`` (before drive tracking), row ``i`` for robot ``i``.

        Args:
            positions: ``(n, 2)`` own positions.
            velocities: ``(n, 2)`` own velocities.
            goals: ``(n, 2)``.
            headings: ``(n,)``.
            at_goal: ``(n,)`` bool.
            neighbors: ``(n, K, 5)`` perceived neighbours, relative positions, padded.
            counts: ``(n,)`` valid neighbour rows.
            walls: ``(m, 2, 2)`` known wall segments.
            radii_m: ``(n,)`` robot radii.
            max_speeds_mps: ``(n,)`` robot speed limits.
            drive: ``diff`` or ``omni``.
            dt_s: Control step.
            rows: Which rule-state rows the inputs' rows are (``None``: all, in order), for
                teams whose robots leave during the episode.
            walls_near: ``(n, m)`` bool, the walls each robot knows of (``None``: all), for the
                route to the goal.
        """
        state = (self.lanes, self.has_lane, self.timers, self.yield_dirs)
        if rows is not None:
            state = tuple(array[rows] for array in state)
        lanes, has_lane, timers, yield_dirs = state
        o = self.params.orca
        max_speeds = max_speeds_mps if o.max_speed is None else np.full(len(positions), o.max_speed)
        radii = planning_radius(o, radii_m, max_speeds, drive, dt_s)
        squeeze_radii, squeeze_cuts = squeeze_margins(self.params, radii_m, max_speeds, drive, dt_s)
        pref0s = seek_velocities(o, positions, goals, max_speeds, radii, radii_m, walls, walls_near)
        obstacles = self._walls.get(walls)
        segments = np.ascontiguousarray(walls, dtype=np.float64).reshape(-1, 4)
        new = corca_velocities(
            positions, velocities, goals, headings, at_goal, pref0s, max_speeds, neighbors,
            counts, radii, squeeze_radii, squeeze_cuts, segments, obstacles.vertices,
            obstacles.links, self._orca, dt_s, self._flags, self._constants, lanes, has_lane,
            timers, yield_dirs,
        )  # fmt: skip
        if rows is not None:
            for whole, part in zip(
                (self.lanes, self.has_lane, self.timers, self.yield_dirs), state, strict=True
            ):
                whole[rows] = part
        return np.asarray(new)


class CorcaPolicy:
    """C-ORCA for one robot, from its own :class:`RobotObservation`, tracked on its drive.

    A :class:`CorcaController` of one row, so it computes exactly what :class:`CorcaBatchPolicy`
    computes for that robot.

    Args:
        params: C-ORCA settings; defaults to :class:`CorcaParams`'s.
    """

    def __init__(self, params: CorcaParams | None = None) -> None:
        self.params = params if params is not None else CorcaParams()
        self._controller = CorcaController(self.params)
        self.reset()

    def reset(self, seed: int | None = None) -> None:
        """Clear the lane, the timers and the wall cache (the policy draws no random numbers)."""
        self._controller.reset(1)

    @property
    def yielding(self) -> bool:
        """Whether the robot is backing away under deadlock recovery."""
        return bool(self._controller.timers[0, 1] > 0.0)

    def act(self, observation: RobotObservation) -> np.ndarray:
        """Normalized action, shape ``(2,)``, in ``[-1, 1]``."""
        velocity = self.desired_velocity(observation)
        action = velocity_to_action(velocity, observation)
        if observation.drive != "diff":
            return action
        neighbors = np.array(observation.neighbors, dtype=np.float64).reshape(1, -1, 5)
        return guard_close_quarters(
            self.params, action.reshape(1, 2), velocity.reshape(1, 2),
            np.array([observation.heading_rad]), np.array([observation.turn_rate_radps]),
            np.array([observation.max_accel_mps2]), np.array([observation.max_turn_accel_radps2]),
            np.array([observation.max_speed_mps]), np.array([observation.max_turn_rate_radps]),
            neighbors, np.array([neighbors.shape[1]], dtype=np.int64),
            np.asarray(observation.footprint_body_m, dtype=np.float64).reshape(1, 4),
            observation.dt_s,
        )[0]  # fmt: skip

    def desired_velocity(self, observation: RobotObservation) -> np.ndarray:
        """C-ORCA's new world-frame velocity for this robot (before drive tracking)."""
        neighbors = np.array(observation.neighbors, dtype=np.float64).reshape(1, -1, 5)
        return self._controller.velocities(
            np.asarray(observation.position_world, dtype=np.float64).reshape(1, 2),
            np.asarray(observation.velocity_world, dtype=np.float64).reshape(1, 2),
            np.asarray(observation.goal_world, dtype=np.float64).reshape(1, 2),
            np.array([observation.heading_rad]),
            np.array([observation.at_goal]),
            neighbors,
            np.array([neighbors.shape[1]], dtype=np.int64),
            observation.walls,
            np.array([observation.radius_m]),
            np.array([observation.max_speed_mps]),
            observation.drive,
            observation.dt_s,
        )[0]


class CorcaBatchPolicy:
    """C-ORCA for a whole team in one compiled call: one independent controller per row.

    Row ``i`` comes from row ``i`` of the :class:`ObservationBatch` alone and its own rule
    state, so it equals what :class:`CorcaPolicy` computes for that robot. As for
    :class:`~corca_env.policies.orca.OrcaBatchPolicy`, the walls are the known map, of which
    ORCA only uses the edges near each robot.

    Args:
        params: C-ORCA settings; defaults to :class:`CorcaParams`'s.
    """

    def __init__(self, params: CorcaParams | None = None) -> None:
        self.params = params if params is not None else CorcaParams()
        self._controller = CorcaController(self.params)
        self._agents: tuple[str, ...] = ()
        self._rows: dict[str, int] = {}

    def reset(self, seeds: Mapping[str, int | None]) -> None:
        """Fresh rule state for these agents (C-ORCA draws no random numbers)."""
        self._agents = tuple(seeds)
        self._rows = {agent: i for i, agent in enumerate(self._agents)}
        self._controller.reset(len(self._agents))

    def act_batch(self, batch: ObservationBatch) -> np.ndarray:
        """Normalized actions ``(n, 2)``, row ``i`` for ``batch.agents[i]``.

        Raises:
            ValueError: On an agent that :meth:`reset` was not given (its rule state is missing).
        """
        rows = None
        if batch.agents != self._agents:
            unknown = [a for a in batch.agents if a not in self._rows]
            if unknown:
                raise ValueError(
                    f"agents {unknown} were not given to reset() (it had {list(self._agents)}): "
                    "reset the team for each episode with its agents"
                )
            rows = np.array([self._rows[a] for a in batch.agents], dtype=np.int64)
        velocities = self._controller.velocities(
            batch.positions_world, batch.velocities_world, batch.goals_world, batch.headings_rad,
            batch.at_goal, batch.neighbors, batch.neighbor_counts, batch.walls, batch.radii_m,
            batch.max_speeds_mps, batch.drive, batch.dt_s, rows, batch.walls_near,
        )  # fmt: skip
        actions = velocities_to_actions(
            velocities,
            batch.headings_rad,
            batch.max_speeds_mps,
            batch.max_turn_rates_radps,
            batch.max_turn_accels_radps2,
            batch.dt_s,
            batch.drive,
        )
        if batch.drive != "diff":
            return actions
        return guard_close_quarters(
            self.params, actions, velocities, batch.headings_rad, batch.turn_rates_radps,
            batch.max_accels_mps2, batch.max_turn_accels_radps2, batch.max_speeds_mps,
            batch.max_turn_rates_radps, batch.neighbors, batch.neighbor_counts,
            batch.footprints_body_m, batch.dt_s,
        )  # fmt: skip
