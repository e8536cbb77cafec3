"""The simulation core: one episode of N robots, index-based, with no PettingZoo or Gymnasium.

An :class:`Episode` owns the pymunk world, the sensor suite, the goal schedule, the metrics, the
episode's generators and the step count. ``reset(seed)`` starts an episode; ``advance(commands)``
runs one control step (physics, arrivals, metrics, sensing, rewards, end flags) and returns
:class:`StepArrays`; ``frame()`` and ``observation_batch()`` are what rendering and policies read.
Robot ``i`` is row ``i`` of every array; names are the adapter's business.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from corca_env.config import EnvConfig
from corca_env.data_types import (
    EpisodeSetup,
    ObservationBatch,
    StepRecord,
    fast_frozen,
    read_only,
)
from corca_env.geometry import walls_within
from corca_env.metrics import EpisodeMetrics
from corca_env.metrics.monitor import steps_for
from corca_env.physics.robot import footprint_corners
from corca_env.physics.world import World
from corca_env.scenarios import ScenarioSpec, build_scenario
from corca_env.scenarios.registry import scenario_params
from corca_env.scenarios.schedule import GoalSchedule
from corca_env.sensors.base import SensorScene
from corca_env.sensors.estimation_quality import EstimationQuality
from corca_env.sensors.neighbors import PerceivedNeighbors
from corca_env.sensors.sonar import MOUNT_POSES_BODY
from corca_env.sensors.suite import sensor_suite
from corca_env.sim.encoding import encode_frames
from corca_env.sim.frame import Frame
from corca_env.sim.rewards import RewardInputs, RewardTable
from corca_env.sim.step_math import FINISH_CODES, StepMasks, goal_progress, step_outcome


class StepArrays(NamedTuple):
    """One control step as arrays over all ``N`` robots (rows of robots that did not act: zeros).

    Attributes:
        acted: Robots that were live for this step, ``(N,)`` bool.
        observations: Flat observations after the step, ``(N, D)`` float32.
        rewards: ``(N,)``, the weighted sum of ``reward_terms``.
        reward_terms: ``(N, K)`` weighted terms, columns
            :data:`~corca_env.sim.rewards.REWARD_TERMS`.
        terminated: ``(N,)`` bool.
        truncated: ``(N,)`` bool (never together with ``terminated``).
        halted: ``(N,)`` bool, the monitor's halt flag.
        in_deadlock: ``(N,)`` bool.
        in_group_stall: ``(N,)`` bool, in a group of stalled robots
            (:mod:`~corca_env.metrics.group_stall`).
        collided: A contact began this step, ``(N,)`` bool.
        at_goal: Parked at the final goal, ``(N,)`` bool.
        goals_reached: Goals reached so far, ``(N,)``.
        record: The step as the metrics saw it.
    """

    acted: np.ndarray
    observations: np.ndarray
    rewards: np.ndarray
    reward_terms: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray
    halted: np.ndarray
    in_deadlock: np.ndarray
    in_group_stall: np.ndarray
    collided: np.ndarray
    at_goal: np.ndarray
    goals_reached: np.ndarray
    record: StepRecord


class Episode:
    """One episode of the configured scenario, advanced one control step at a time.

    Args:
        config: The env configuration (validated; the scenario is checked with a throw-away
            draw so that bad values fail here, not at the first reset).
    """

    def __init__(self, config: EnvConfig) -> None:
        self.config = config
        self.num_robots = int(scenario_params(config.scenario).num_robots)
        self.corners_body = footprint_corners(config.robot)
        c = self.corners_body
        self.footprint_body = np.array([c[:, 0].min(), c[:, 0].max(), c[:, 1].min(), c[:, 1].max()])
        self.sensors = sensor_suite(config, self.num_robots)
        self._finish_code = FINISH_CODES[config.finish_mode]
        self._frozen_on_arrival = config.finish_mode != "hold"
        self._rewards = RewardTable(config.reward)
        self._master_rng: np.random.Generator | None = None
        self._held: np.ndarray | None = None
        self._in_play = read_only(np.zeros(self.num_robots, dtype=bool))
        self._no_contacts = read_only(np.zeros(self.num_robots, dtype=np.int64))
        self.live = read_only(np.zeros(self.num_robots, dtype=bool))
        """Robots that act in the next step (read-only; replaced when robots leave)."""
        self.live_changed = False
        self.step_count = 0
        self.last_record: StepRecord | None = None
        build_scenario(config.scenario, config.robot.radius_m, np.random.default_rng(0))

    # ------------------------------------------------------------------ lifecycle
    def reset(self, seed: int | None = None) -> None:
        """Start an episode; ``seed`` reseeds every generator, ``None`` continues the stream.

        Raises:
            ValueError: A seed that is not a non-negative integer.
        """
        if seed is not None and (
            isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0
        ):
            raise ValueError(f"seed={seed!r} is not allowed: expected None or an integer >= 0")
        if seed is not None or self._master_rng is None:
            self._master_rng = np.random.default_rng(seed)
        scenario_rng, sensor_rng, dispatch_rng = self._master_rng.spawn(3)
        config = self.config
        n = self.num_robots
        self.spec: ScenarioSpec = build_scenario(
            config.scenario, config.robot.radius_m, scenario_rng
        )
        roam = config.finish_mode == "roam"
        self.schedule = GoalSchedule(self.spec, roam, dispatch_rng)
        self.world = World(
            self.spec.walls, self.spec.starts, self.spec.max_speeds_mps, config.robot, config.sim
        )
        self.radii = np.full(n, config.robot.radius_m)
        self.sensors.reset(
            SensorScene(self.spec.walls, self.radii, self.corners_body, config.sim.dt_s),
            sensor_rng,
        )
        self._max_steps = config.max_cycles or steps_for(
            config.duration_s or self.spec.duration_s, config.sim.dt_s
        )
        self.active = read_only(np.ones(n, dtype=bool))  # in play; replaced on removals
        self.live = read_only(np.ones(n, dtype=bool))
        self.live_changed = False
        self.step_count = 0
        self.last_record = None
        self._snapshot()
        self._hold()
        self._distances = self._goal_distances()
        self.metrics = EpisodeMetrics(
            config.monitor,
            EpisodeSetup(
                dt_s=config.sim.dt_s,
                radii_m=self.radii,
                max_speeds_mps=self.world.limits.max_speed_mps,
                starts_world=self.spec.starts[:, :2].copy(),
                episodic=self.spec.episodic and not roam,
            ),
        )
        self._frames: np.ndarray | None = None
        self._static = self._static_rows()
        self.quality: EstimationQuality | None = None
        if config.perception.model != "exact":  # score the estimate against the truth
            self.quality = EstimationQuality(self.spec.walls)
        self._sense()

    def _static_rows(self) -> dict[str, np.ndarray]:
        """Per-robot facts fixed for the episode, as read-only arrays every batch may share."""
        limits = self.world.limits
        static = {
            "radii_m": self.radii,
            "footprints_body_m": np.tile(self.footprint_body, (self.num_robots, 1)),
            "max_speeds_mps": limits.max_speed_mps,
            "max_turn_rates_radps": limits.max_turn_rate_radps,
            "max_accels_mps2": limits.max_accel_mps2,
            "max_turn_accels_radps2": limits.max_turn_accel_radps2,
        }
        return {name: read_only(np.array(v, dtype=np.float64)) for name, v in static.items()}

    def advance(self, commands: np.ndarray) -> StepArrays:
        """One control step from ``(N, 2)`` normalized commands (rows of robots not live ignored).

        Physics first, then arrivals and goals, metrics, sensing, rewards and the end flags;
        robots that end this step are no longer :attr:`live` afterwards. Parked robots' commands
        are zeroed (they stand still) except under ``finish_mode: hold``, where an arrived
        robot keeps acting on its own observation (its goal stays its goal, it is not counted
        again, and the metrics treat it as finished).
        """
        acted = self.live
        self.live_changed = False
        schedule = self.schedule
        if self._held is not None:  # parked (except under ``hold``) or out of play
            commands[self._held] = 0.0
        events = self.world.step(commands)
        self._snapshot()
        contacts = self._no_contacts
        robot_contacts = 0
        if events:
            contacts = np.zeros(self.num_robots, dtype=np.int64)
            for event in events:
                contacts[event.robot] += 1
                if event.other >= 0:
                    contacts[event.other] += 1
                    robot_contacts += 1
        self.step_count += 1
        distances, progress, arrived, arrivals = goal_progress(
            self.poses, schedule.goals, self._distances, schedule.parked, self.active,
            self.config.goal_tolerance_m,
        )  # fmt: skip
        if arrivals:
            schedule.arrive(arrived)
            distances = self._goal_distances()
            self._hold()
        self._distances = distances
        at_goal = schedule.parked  # read-only, replaced on arrivals: shared, not copied
        touching = self.world.touching()
        record = fast_frozen(
            StepRecord,
            time_s=self.time_s,
            positions_world=self.poses[:, :2],
            velocities_world=self.velocities,
            turn_rates_radps=self.turn_rates,
            goals_world=schedule.goals,
            at_goal=at_goal,
            active=self.active,
            arrived=arrived,
            touching=touching,
            new_robot_contacts=robot_contacts,
            new_wall_contacts=len(events) - robot_contacts,
        )
        self.last_record = record
        flags = self.metrics.update(record)
        out_of_time = self.step_count >= self._max_steps
        self._sense()
        inputs = RewardInputs(
            progress, arrived, contacts, flags.halted, touching, self._in_play, self.poses,
            self.sonar_m,
        )  # fmt: skip
        masks = StepMasks(
            arrived, flags.halted, flags.in_deadlock, self.metrics.in_group_stall, acted, at_goal
        )
        outcome = step_outcome(
            self._rewards.unweighted(inputs), self._rewards.weights, masks, contacts,
            self._finish_code, out_of_time,
        )  # fmt: skip
        if out_of_time or outcome.ended:
            going_on = acted & ~(outcome.terminated | outcome.truncated)
            gone = self.live & ~going_on
            self.live = read_only(self.live & going_on)
            self.live_changed = bool(gone.any())
            if self.config.finish_mode == "remove":
                self.active = read_only(self.active & ~gone)
                for robot in np.flatnonzero(gone):
                    self.world.disable(int(robot))
                self._hold()
        assert self._frames is not None
        return StepArrays(  # positional: a named tuple's keyword call costs a microsecond more
            acted,
            self._frames.copy(),
            outcome.rewards,
            outcome.terms,
            outcome.terminated,
            outcome.truncated,
            outcome.halted,
            outcome.in_deadlock,
            outcome.in_group_stall,
            outcome.collided,
            at_goal,
            schedule.goals_reached,
            record,
        )

    def _hold(self) -> None:
        """Note the robots in play and those whose commands are zeroed.

        In play: active and not parked. Zeroed: out of play, or parked unless the finish mode
        is ``hold`` (``_held`` is ``None`` when none is). Both change only on arrivals and
        removals, so they are kept, not recomputed each step.
        """
        in_play = self.active & ~self.schedule.parked
        held = ~in_play if self._frozen_on_arrival else ~self.active
        self._held = held if held.any() else None
        self._in_play = read_only(in_play)

    @property
    def time_s(self) -> float:
        """Simulated time of the current step."""
        return self.step_count * self.config.sim.dt_s

    # ------------------------------------------------------------------ sensing
    def _snapshot(self) -> None:
        """Copy the world's poses, velocities and turn rates once per step, for all readers."""
        self.poses, self.velocities, self.turn_rates = self.world.snapshot()

    def _goal_distances(self) -> np.ndarray:
        delta = self.schedule.goals - self.poses[:, :2]
        return np.asarray(np.hypot(delta[:, 0], delta[:, 1]))

    def _sense(self) -> None:
        """Every sensor's reading and the flat observation frames, from the step's snapshot."""
        readings = self.sensors.measure(self.poses, self.velocities, self.turn_rates, self.active)
        self.sonar_m: np.ndarray = readings["sonar"]
        self.neighbors: PerceivedNeighbors = readings["neighbors"]
        if self.quality is not None and self.step_count:
            table = self.neighbors.table
            self.quality.update(
                self.poses[:, :2], self.velocities, self.active, table, self.neighbors.counts
            )
        limits = self.world.limits
        frame = encode_frames(
            self.config,
            self.sonar_m,
            self.poses,
            self.velocities,
            self.turn_rates,
            self.schedule.goals,
            limits.max_speed_mps,
            limits.max_turn_rate_radps,
            self.neighbors.table,
            self.neighbors.counts,
        )
        stack = self.config.observation.frame_stack
        if stack == 1:
            self._frames = frame
        elif self._frames is None:
            self._frames = np.tile(frame, (1, stack))
        else:
            width = frame.shape[1]
            self._frames = np.concatenate((self._frames[:, width:], frame), axis=1)

    @property
    def flat_observations(self) -> np.ndarray:
        """``(N, D)`` the flat observations of the current step (a fresh copy)."""
        assert self._frames is not None
        return self._frames.copy()

    def observation_batch(self, rows: np.ndarray, agents: tuple[str, ...]) -> ObservationBatch:
        """The structured observations of robots ``rows`` (named ``agents``).

        Each row holds only what that robot senses or knows of itself: odometry, goal, sonar,
        the perceived neighbours, the known walls within ``perception.wall_range_m`` and the
        flat RL vector of the same step. The step's arrays are fresh copies (never views of
        the core's state); the robots' fixed facts (radii, footprints, limits) are read-only
        arrays shared for the episode.
        """
        assert self._frames is not None
        static = self._static
        schedule = self.schedule
        index: np.ndarray | slice = rows
        if len(rows) == self.num_robots:  # every robot in order: plain copies, no gathers
            index = slice(None)
        else:
            static = {name: values[rows] for name, values in static.items()}
        walls = self.spec.walls
        poses = self.poses[index]  # the core's own array for all robots: only read here
        near = walls_within(poses, walls, self.config.perception.wall_range_m)
        return fast_frozen(
            ObservationBatch,
            agents=agents,
            time_s=self.time_s,
            positions_world=poses[:, :2].copy(),
            headings_rad=poses[:, 2].copy(),
            velocities_world=self.velocities[index].copy(),
            turn_rates_radps=self.turn_rates[index].copy(),
            goals_world=schedule.goals[index].copy(),
            at_goal=(schedule.parked | (self._distances <= self.config.goal_tolerance_m))[index],
            sonar_ranges_m=self.sonar_m[index].copy(),
            sonar_mounts_body=MOUNT_POSES_BODY,
            neighbors=self.neighbors.table[index].copy(),
            neighbor_counts=self.neighbors.counts[index].copy(),
            walls=walls,
            walls_near=near,
            drive=self.config.robot.drive,
            dt_s=self.config.sim.dt_s,
            flat=self._frames[index].copy(),
            **static,
        )

    def frame(self) -> Frame:
        """A read-only snapshot of the current step for drawing and inspection."""
        return Frame(
            time_s=self.time_s,
            poses=self.poses.copy(),
            velocities=self.velocities.copy(),
            goals=self.schedule.goals,
            active=self.active,
            parked=self.schedule.parked,
            sonar_m=self.sonar_m.copy(),
            sonar_range_max_m=self.config.sonar.range_max_m,
            walls=self.spec.walls,
            bounds=self.spec.bounds,
            corners_body=self.corners_body,
        )

    # ------------------------------------------------------------------ metrics
    @property
    def setup(self) -> EpisodeSetup:
        """The static facts of the current episode that the metrics use."""
        return self.metrics.setup

    def summary(self) -> dict[str, Any]:
        """The episode's metrics so far (the same numbers for every policy).

        With estimated perception, also the estimate's quality against the truth, keys
        ``estimator_*`` (recall within 2.5 m, matched errors, ghosts per robot-step).
        """
        out = dict(self.metrics.summary())
        if self.quality is not None:
            for key, value in self.quality.summary().items():
                out[f"estimator_{key}"] = None if value != value else value  # NaN: undefined
        return out
