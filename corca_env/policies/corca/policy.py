"""C-ORCA as a decentralized policy: one controller of n rows; one robot is a team of one."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from corca_env.data_types import ObservationBatch, RobotObservation
from corca_env.policies.corca.kernel import StepSettings, TeamRows, team_step
from corca_env.policies.corca.params import CorcaParams
from corca_env.policies.corca.rules.base import (
    RuleState,
    World,
    constants,
    flags,
    fresh_state,
)
from corca_env.policies.corca.rules.passage import passages
from corca_env.policies.corca.rules.squeeze import squeeze_margins
from corca_env.policies.drive import check_drive
from corca_env.policies.orca.lines import WallCache
from corca_env.policies.orca.policy import planning_radius

Margins = tuple[np.ndarray, np.ndarray, np.ndarray]
"""ORCA radii, squeeze radii and squeeze cuts, one row per robot."""


def _same(key: tuple[Any, ...], other: tuple[Any, ...]) -> bool:
    """Whether two margin keys hold the same arrays (identity) and equal drive and step."""
    return key[0] is other[0] and key[1] is other[1] and key[2:] == other[2:]


class CorcaController:
    """ORCA towards the goal with traffic-rule priorities, for ``n`` independent robots.

    Each step, per robot and from that robot's inputs only: classify the neighbours, set the
    per-pair shares (right priority, overtaking, passage priority: who is not at a narrow gap
    gives way to who comes out of it, and waits), shape the preferred velocity (keep-left lane,
    overtaking lane change, left turn), solve ORCA with those shares (slower, with the smaller
    margin, where it stops short: squeeze), then advance deadlock recovery; on ``diff``, guard
    the tracked actions in close quarters (:mod:`.kernel`, :mod:`.rules`). The rule state
    (:class:`~.rules.base.RuleState`) is one row per robot, cleared by :meth:`reset`.

    Args:
        params: C-ORCA settings.
    """

    def __init__(self, params: CorcaParams) -> None:
        self.params = params
        # the kernel takes the fixed settings as plain tuples (see kernel.team_step)
        self._settings_of: tuple[tuple[Any, ...], tuple[Any, ...]] | None = None
        self._flags_plain = tuple(flags(params.rules))
        self._constants_plain = tuple(constants(params.thresholds))
        self._walls = WallCache()
        self._gaps_of: np.ndarray | None = None
        self._gaps = np.zeros((0, 3))
        self._margins_of: tuple[tuple[Any, ...], Margins] | None = None
        self._segments_of: np.ndarray | None = None
        self._segment_rows = np.zeros((0, 4))
        self.state = fresh_state(0)

    def reset(self, count: int) -> None:
        """Fresh rule state for ``count`` robots (C-ORCA draws no random numbers)."""
        self.state = fresh_state(count)
        self._walls.clear()
        self._gaps_of = None
        self._margins_of = None
        self._segments_of = None

    def velocities(self, batch: ObservationBatch, rows: np.ndarray | None = None) -> np.ndarray:
        """New world-frame velocities ``(n, 2)`` (before drive tracking), row ``i`` for robot ``i``.

        Args:
            batch: The robots' own observations; the known walls are the map, of which each
                robot routes round those near it (``walls_near``) and ORCA uses the edges near it.
            rows: Which rule-state rows the batch's rows are (``None``: all, in order), for
                teams whose robots leave during the episode.
        """
        return self._step(batch, rows)[0]

    def act(self, batch: ObservationBatch, rows: np.ndarray | None = None) -> np.ndarray:
        """Normalized actions ``(n, 2)``: :meth:`velocities`, tracked, guarded on ``diff``."""
        return self._step(batch, rows)[1]

    def _step(self, batch: ObservationBatch, rows: np.ndarray | None) -> np.ndarray:
        """``(2, n, 2)``: the new velocities and their actions, in one compiled call."""
        state = self.state
        if rows is not None:
            state = RuleState(*(array[rows] for array in self.state))
        o = self.params.orca
        n = len(batch.agents)
        max_speeds = batch.max_speeds_mps if o.max_speed is None else np.full(n, o.max_speed)
        radii, squeeze_radii, squeeze_cuts = self._margins(batch, max_speeds)
        obstacles = self._walls.get(batch.walls)
        segments = self._segments(batch.walls)
        team = TeamRows(
            batch.positions_world, batch.velocities_world, batch.headings_rad,
            batch.turn_rates_radps, batch.goals_world, batch.at_goal, batch.radii_m, max_speeds,
            batch.max_speeds_mps, batch.max_turn_rates_radps, batch.max_accels_mps2,
            batch.max_turn_accels_radps2, batch.footprints_body_m, radii, squeeze_radii,
            squeeze_cuts, batch.neighbors, batch.neighbor_counts, batch.walls_near,
            batch.sonar_ranges_m, batch.sonar_mounts_body,
        )  # fmt: skip
        world = World(segments, obstacles.vertices, obstacles.links, self._passages(segments))
        out = np.empty((2, n, 2))
        team_step(
            tuple(team), tuple(world), self._settings(batch), self._flags_plain,
            self._constants_plain, tuple(state), out,
        )  # fmt: skip
        if rows is not None:
            for whole, part in zip(self.state, state, strict=True):
                whole[rows] = part
        return out

    def _settings(self, batch: ObservationBatch) -> tuple[Any, ...]:
        """The kernel's :class:`~.kernel.StepSettings` for this batch, as a plain tuple.

        Kept while the drive, the control step and whether there are walls stay the same.
        """
        key = (batch.drive, batch.dt_s, len(batch.walls) > 0)
        if self._settings_of is None or key != self._settings_of[0]:
            check_drive(batch.drive)
            o = self.params.orca
            settings = StepSettings(
                float(o.neighbor_dist), int(o.max_neighbors), float(o.time_horizon),
                float(o.time_horizon_obst), float(o.slowdown_dist_m),
                bool(o.route_around_walls and len(batch.walls) > 0), float(o.route_engage_m),
                float(batch.dt_s), batch.drive == "omni",
            )  # fmt: skip
            self._settings_of = (key, tuple(settings))
        return self._settings_of[1]

    def _margins(self, batch: ObservationBatch, max_speeds: np.ndarray) -> Margins:
        """ORCA radii, squeeze radii and squeeze cuts of the batch's robots.

        They depend only on the robots' fixed facts; a team's batches share those as the same
        read-only arrays every step, so the margins are kept while those arrays are.
        """
        key = (batch.radii_m, max_speeds, batch.drive, batch.dt_s)  # holds the arrays alive
        fixed = not (batch.radii_m.flags.writeable or max_speeds.flags.writeable)
        cached = self._margins_of
        if fixed and cached is not None and _same(key, cached[0]):
            return cached[1]
        o = self.params.orca
        radii = planning_radius(o, batch.radii_m, max_speeds, batch.drive, batch.dt_s)
        squeeze_radii, squeeze_cuts = squeeze_margins(
            self.params, batch.radii_m, max_speeds, batch.drive, batch.dt_s
        )
        margins = (radii, squeeze_radii, squeeze_cuts)
        self._margins_of = (key, margins) if fixed else None
        return margins

    def _segments(self, walls: np.ndarray) -> np.ndarray:
        """The known walls as ``(W, 4)`` rows, kept while the batches share one walls array."""
        if walls is not self._segments_of:
            self._segments_of = walls
            self._segment_rows = np.ascontiguousarray(walls, dtype=np.float64).reshape(-1, 4)
        return self._segment_rows

    def _passages(self, segments: np.ndarray) -> np.ndarray:
        """The gaps of the known walls (:func:`~.rules.passage.passages`), once per map.

        Empty while passage priority is off: the kernel reads them only for that rule.
        """
        if not self.params.rules.passage_priority:
            return self._gaps  # stays empty
        if self._gaps_of is None or not (
            segments is self._gaps_of or np.array_equal(segments, self._gaps_of)
        ):
            self._gaps = passages(segments)
            self._gaps_of = segments
        return self._gaps


class CorcaPolicy:
    """C-ORCA for one robot, from its own :class:`RobotObservation`, tracked on its drive.

    A :class:`CorcaController` of one row fed a team of one
    (:meth:`~corca_env.data_types.ObservationBatch.of`), so it computes exactly what
    :class:`CorcaBatchPolicy` computes for that robot.

    Args:
        params: C-ORCA settings; defaults to :class:`CorcaParams`'s.
    """

    def __init__(self, params: CorcaParams | None = None) -> None:
        self.params = params if params is not None else CorcaParams()
        self._controller = CorcaController(self.params)
        self.reset()

    def reset(self, seed: int | None = None) -> None:
        """Clear the rule state and the wall cache (the policy draws no random numbers)."""
        self._controller.reset(1)

    @property
    def state(self) -> RuleState:
        """The robot's rule state (one row)."""
        return self._controller.state

    @property
    def yielding(self) -> bool:
        """Whether the robot is backing away under deadlock recovery."""
        return bool(self._controller.state.yield_s[0] > 0.0)

    def act(self, observation: RobotObservation) -> np.ndarray:
        """Normalized action, shape ``(2,)``, in ``[-1, 1]``."""
        return self._controller.act(ObservationBatch.of(observation))[0]

    def desired_velocity(self, observation: RobotObservation) -> np.ndarray:
        """C-ORCA's new world-frame velocity for this robot (before drive tracking)."""
        return self._controller.velocities(ObservationBatch.of(observation))[0]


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
        return self._controller.act(batch, rows)
