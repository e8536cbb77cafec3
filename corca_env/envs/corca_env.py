"""The PettingZoo parallel environment: a thin adapter over the world, sensors and metrics."""

from __future__ import annotations

from typing import Any, NamedTuple, NoReturn

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from corca_env.config import EnvConfig
from corca_env.data_types import EpisodeSetup, ObservationBatch, RobotObservation, StepRecord
from corca_env.envs import observation as obs_encoding
from corca_env.envs.step_math import (
    FINISH_CODES,
    clearance_deficit,
    goal_progress,
    passing_side,
    step_outcome,
)
from corca_env.geometry import point_segment_distance
from corca_env.metrics import EpisodeMetrics
from corca_env.metrics.monitor import steps_for
from corca_env.physics.robot import footprint_corners
from corca_env.physics.world import World
from corca_env.scenarios import ScenarioSpec, build_scenario
from corca_env.scenarios.registry import scenario_params
from corca_env.sensors.grid import near_pairs
from corca_env.sensors.neighbors import PerceivedNeighbors, RangePerception
from corca_env.sensors.sonar import SonarRing

REWARD_TERMS = (
    "progress", "arrival", "collision", "time", "halt", "passing", "clearance", "touching",
)  # fmt: skip


class ArrayStep(NamedTuple):
    """One control step as arrays over all ``N`` robots (rows of robots that did not act: zeros).

    What :meth:`CorcaParallelEnv.step` turns into PettingZoo dicts; array consumers (evaluation,
    the SB3 adapter) read it from :meth:`CorcaParallelEnv.step_array` directly.

    Attributes:
        acted: Robots that were live agents for this step, ``(N,)`` bool.
        observations: Flat observations after the step, ``(N, D)`` float32.
        rewards: ``(N,)``, the weighted sum of ``reward_terms``.
        reward_terms: ``(N, 8)`` weighted terms, columns :data:`REWARD_TERMS`.
        terminated: ``(N,)`` bool.
        truncated: ``(N,)`` bool (never together with ``terminated``).
        halted: ``(N,)`` bool, the monitor's halt flag.
        in_deadlock: ``(N,)`` bool.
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
    collided: np.ndarray
    at_goal: np.ndarray
    goals_reached: np.ndarray
    record: StepRecord


class CorcaParallelEnv(ParallelEnv):
    """Pioneer 3-AT robots with sonar sharing a walled space, each driving to its goals.

    ## Description
    ``N`` robots (8 by default) of the Pioneer 3-AT footprint (0.626 x 0.505 m box, 12 kg) move in
    a pymunk world of static walls. Every control step (0.1 s, split into physics substeps) each
    robot's action is tracked as a drive set-point under the acceleration bounds. Contacts are
    physical and recorded as events; a deadlock monitor scores halts, deadlocks and collisions
    the same way for any policy.

    ## Agents
    ``robot_0`` ... ``robot_{N-1}``.

    ## Observation Space
    A flat ``float32`` Box, see :mod:`corca_env.envs.observation` for the layout: 16 normalized
    sonar ranges, goal distance and bearing in the body frame, own speeds; optionally the nearest
    perceived neighbours and frame stacking. :meth:`robot_observation` gives the structured
    :class:`RobotObservation` that scripted policies use.

    ## Action Space
    ``Box(-1, 1, (2,), float32)``. ``diff``: ``(v, w)`` scaled by the speed and turn-rate limits;
    ``omni``: body-frame ``(vx, vy)`` scaled by the speed limit, norm capped at it. Finite actions
    outside the box are clipped; non-finite actions, wrong shapes and unknown agents raise
    ``ValueError``. In ``park`` mode an arrived robot's action is ignored (it brakes to a stop).

    ## Rewards
    A weighted sum of named terms, each reported in ``infos[agent]["reward_terms"]``: progress
    (metres closer to the goal), arrival (once per goal), collision (per new contact), time (per
    step), halt (per step while halted), passing (per step, oncoming robots passed on the
    right count up, on the left down; off by default), clearance (per step while the nearest
    sonar echo is inside ``clearance_m``; off by default) and touching (per step in contact with
    another robot; off by default); weights in ``EnvConfig.reward``.

    ## Starting State
    Starts, goals and the goal schedule come from the scenario, built from ``reset(seed)``'s
    generator; the same seed gives the same episode, bit for bit.

    ## Episode End
    ``park``: all agents terminate together once every robot has arrived. ``remove``: each agent
    terminates on arrival and leaves the world. ``roam``: robots get their next waypoint on
    arrival and never terminate (in ``roaming``, a waypoint of the set that no robot is heading
    for, drawn from the seeded generator). All agents are truncated after ``max_cycles`` steps
    if set, else at ``duration_s`` (default: the scenario's).

    ## Arguments
    ``config`` (:class:`EnvConfig`), ``render_mode`` (``None``, ``"rgb_array"``, ``"human"``) and
    ``scenario_id`` (the registered scenario name, used in ``metadata["name"]``). Build envs with
    :func:`corca_env.parallel_env`.

    ## Version History
    * v0: initial release. Later, without a bump (default rewards and trajectories unchanged,
      bit for bit): the optional ``passing``, ``clearance`` and ``touching`` reward terms, off
      by default, and their ``reward_terms`` entries.
    """

    metadata: dict[str, Any] = {
        "name": "corca_v0",
        "render_modes": ["human", "rgb_array"],
        "render_fps": 10,
        "is_parallelizable": True,
    }

    def __init__(
        self,
        config: EnvConfig | None = None,
        render_mode: str | None = None,
        scenario_id: str | None = None,
    ) -> None:
        self.config = config or EnvConfig()
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode={render_mode!r} is not allowed: expected None, 'rgb_array' or 'human'"
            )
        self.render_mode = render_mode
        name = scenario_id or self.config.scenario.name
        self.metadata = {
            **self.metadata,
            "name": f"corca_{name}_v0",
            "render_fps": self.config.render_fps,
        }
        self.num_robots = int(scenario_params(self.config.scenario).num_robots)
        self.possible_agents = [f"robot_{i}" for i in range(self.num_robots)]
        self._all_agents = tuple(self.possible_agents)
        self.agents: list[str] = []
        self._agent_index = {agent: i for i, agent in enumerate(self.possible_agents)}
        self._observation_space = obs_encoding.observation_space(self.config)
        self._action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.observation_spaces = dict.fromkeys(self.possible_agents, self._observation_space)
        self.action_spaces = dict.fromkeys(self.possible_agents, self._action_space)
        self._corners = footprint_corners(self.config.robot)
        self._footprint = np.array(
            [self._corners[:, 0].min(), self._corners[:, 0].max(),
             self._corners[:, 1].min(), self._corners[:, 1].max()]
        )  # fmt: skip
        self._sonar = SonarRing(self.config.sonar)
        self._perception = RangePerception(self.config.perception)
        self._finish_code = FINISH_CODES[self.config.finish_mode]
        self._reward_weights = np.array(
            [getattr(self.config.reward, term) for term in REWARD_TERMS]
        )
        self._no_shaping = np.zeros(self.num_robots)
        self._master_rng: np.random.Generator | None = None
        self._renderer: Any = None
        # Validate the scenario (and fail early on bad values) with a throw-away draw.
        build_scenario(self.config.scenario, self.config.robot.radius_m, np.random.default_rng(0))

    def observation_space(self, agent: str) -> spaces.Box:
        """The (cached, shared) observation space."""
        self._check_agent(agent)
        return self._observation_space

    def action_space(self, agent: str) -> spaces.Box:
        """The (cached, shared) action space."""
        self._check_agent(agent)
        return self._action_space

    def _check_agent(self, agent: str) -> int:
        if agent not in self._agent_index:
            raise ValueError(
                f"unknown agent {agent!r}: expected one of robot_0 ... robot_{self.num_robots - 1}"
            )
        return self._agent_index[agent]

    # ------------------------------------------------------------------ episode lifecycle
    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        """Start an episode; ``seed`` reseeds every generator, ``None`` continues the stream."""
        if seed is not None or self._master_rng is None:
            self._master_rng = np.random.default_rng(seed)
        scenario_rng, self._sensor_rng, self._dispatch_rng = self._master_rng.spawn(3)
        config = self.config
        self.spec: ScenarioSpec = build_scenario(
            config.scenario, config.robot.radius_m, scenario_rng
        )
        n = self.num_robots
        self._waypoints = (
            self.spec.goal_cycle() if config.finish_mode == "roam" else self.spec.waypoints
        )
        self._world = World(
            self.spec.walls, self.spec.starts, self.spec.max_speeds_mps, config.robot, config.sim
        )
        self._wall_rows = self.spec.walls.reshape(-1, 4)
        self._radius_m = config.robot.radius_m
        self._sense_cutoff_m = max(config.perception.range_m, self._sonar.reach_m + self._radius_m)
        self._radii = np.full(n, self._radius_m)
        self._max_steps = config.max_cycles or steps_for(
            config.duration_s or self.spec.duration_s, config.sim.dt_s
        )
        self._leg = np.zeros(n, dtype=np.int64)
        self._goals = self._waypoints[:, 0].copy()
        self._active = np.ones(n, dtype=bool)
        self._parked = np.zeros(n, dtype=bool)
        self._goals_reached = np.zeros(n, dtype=np.int64)
        self._step_count = 0
        self._snapshot()
        self._distances = self._goal_distances()
        self.agents = list(self.possible_agents)
        self._live = set(self.agents)
        self._live_mask = np.ones(self.num_robots, dtype=bool)
        self._metrics = EpisodeMetrics(
            config.monitor,
            EpisodeSetup(
                dt_s=config.sim.dt_s,
                radii_m=self._radii,
                max_speeds_mps=self._world.limits.max_speed_mps,
                starts_world=self.spec.starts[:, :2].copy(),
                episodic=self.spec.episodic and config.finish_mode != "roam",
            ),
        )
        self._frames: np.ndarray | None = None
        self._sense()
        observations = self._observations(list(self.agents))
        infos: dict[str, dict[str, Any]] = {a: {} for a in self.agents}
        if self._renderer is not None:
            self._renderer.reset()
        if self.render_mode == "human":
            self.render()
        return observations, infos

    def step(
        self, actions: dict[str, Any]
    ) -> tuple[
        dict[str, np.ndarray],
        dict[str, float],
        dict[str, bool],
        dict[str, bool],
        dict[str, dict[str, Any]],
    ]:
        """Apply every live agent's action for one control step (see the class docstring)."""
        if not self.agents:
            raise RuntimeError("step() called with no live agents: call reset() first")
        live = list(self.agents)
        step = self._advance(self._validate_actions(actions))
        rewards, terminations, truncations, infos = {}, {}, {}, {}
        rewards_list, terminated, truncated = (
            step.rewards.tolist(), step.terminated.tolist(), step.truncated.tolist()
        )  # fmt: skip
        halted, in_deadlock = step.halted.tolist(), step.in_deadlock.tolist()
        collided, parked = step.collided.tolist(), step.at_goal.tolist()
        reached, term_rows = step.goals_reached.tolist(), step.reward_terms.tolist()
        observations = {}
        for agent in live:
            i = self._agent_index[agent]
            observations[agent] = step.observations[i]
            rewards[agent] = rewards_list[i]
            terminations[agent] = terminated[i]
            truncations[agent] = truncated[i]
            infos[agent] = {
                "reward_terms": dict(zip(REWARD_TERMS, term_rows[i], strict=True)),
                "halted": halted[i],
                "in_deadlock": in_deadlock[i],
                "collided": collided[i],
                "at_goal": parked[i],
                "goals_reached": reached[i],
            }
        if not self.agents:
            summary = self.episode_summary()
            for agent in live:
                infos[agent]["episode"] = summary
        return observations, rewards, terminations, truncations, infos

    def step_array(self, actions: np.ndarray) -> ArrayStep:
        """:meth:`step` for array consumers: the same dynamics, arrays instead of dicts.

        Args:
            actions: ``(len(agents), 2)``, row ``i`` for ``agents[i]``.

        Raises:
            ValueError: On a wrong shape or a non-finite action (naming the agent).
        """
        if not self.agents:
            raise RuntimeError("step_array() called with no live agents: call reset() first")
        values = np.asarray(actions, dtype=np.float64)
        if values.shape != (len(self.agents), 2) or not np.isfinite(values).all():
            self._explain_bad_values(dict(zip(self.agents, values, strict=False)), values.shape)
        commands = np.zeros((self.num_robots, 2))
        commands[self._live_mask] = values  # agents are listed in robot order
        return self._advance(commands)

    def _advance(self, commands: np.ndarray) -> ArrayStep:
        """One control step from ``(N, 2)`` commands: physics, arrivals, metrics, sensing."""
        acted = self._live_mask.copy()
        commands[self._parked | ~self._active] = 0.0
        events = self._world.step(commands)
        self._snapshot()
        n = self.num_robots
        contacts = np.zeros(n, dtype=np.int64)
        robot_contacts = wall_contacts = 0
        for event in events:
            contacts[event.robot] += 1
            if event.other >= 0:
                contacts[event.other] += 1
                robot_contacts += 1
            else:
                wall_contacts += 1
        self._step_count += 1
        time_s = self._step_count * self.config.sim.dt_s
        distances, progress, arrived = goal_progress(
            self._poses, self._goals, self._distances, self._parked, self._active,
            self.config.goal_tolerance_m,
        )  # fmt: skip
        if arrived.any():
            self._handle_arrivals(arrived)
            distances = self._goal_distances()
        self._distances = distances
        at_goal = self._parked.copy()
        touching = self._world.touching()
        record = StepRecord(
            time_s=time_s,
            positions_world=self._poses[:, :2],
            velocities_world=self._velocities,
            turn_rates_radps=self._turn_rates,
            goals_world=self._goals.copy(),
            at_goal=at_goal,
            active=self._active.copy(),
            arrived=arrived,
            touching=touching,
            new_robot_contacts=robot_contacts,
            new_wall_contacts=wall_contacts,
        )
        self.last_record = record
        flags = self._metrics.update(record)
        out_of_time = self._step_count >= self._max_steps
        self._sense()
        reward = self.config.reward
        in_play = self._active & ~self._parked
        passing = clearance = self._no_shaping
        if reward.passing:
            passing = passing_side(
                self._poses, in_play, reward.passing_range_m, reward.passing_lane_m
            )
        if reward.clearance:
            clearance = clearance_deficit(self._sonar_m, in_play, reward.clearance_m)
        terms, rewards, terminated, truncated, halted, in_deadlock, collided = step_outcome(
            progress, arrived, contacts, passing, clearance, touching, flags.halted,
            flags.in_deadlock, acted, at_goal, self._reward_weights, self._finish_code,
            out_of_time,
        )  # fmt: skip
        if out_of_time or terminated.any():
            live = list(self.agents)
            self.agents = [a for a in live if acted[self._agent_index[a]] and not (
                terminated[self._agent_index[a]] or truncated[self._agent_index[a]]
            )]  # fmt: skip
            self._live = set(self.agents)
            self._live_mask[[self._agent_index[a] for a in live if a not in self._live]] = False
            if self.config.finish_mode == "remove":
                for agent in live:
                    if agent not in self._live:
                        self._deactivate(self._agent_index[agent])
        if self.render_mode == "human":
            self.render()
        assert self._frames is not None
        return ArrayStep(
            acted=acted,
            observations=self._frames.copy(),
            rewards=rewards,
            reward_terms=terms,
            terminated=terminated,
            truncated=truncated,
            halted=halted,
            in_deadlock=in_deadlock,
            collided=collided,
            at_goal=at_goal,
            goals_reached=self._goals_reached.copy(),
            record=record,
        )

    def _validate_actions(self, actions: dict[str, Any]) -> np.ndarray:
        """Stack the live agents' actions into ``(N, 2)``; raise ``ValueError`` naming the agent."""
        if not isinstance(actions, dict):
            raise ValueError(
                f"actions must be a dict agent -> action, got {type(actions).__name__}"
            )
        if len(actions) != len(self.agents) or not all(a in self._live for a in actions):
            self._explain_bad_keys(actions)
        commands = np.zeros((self.num_robots, 2))
        try:
            values = np.array(list(actions.values()), dtype=float)
        except (ValueError, TypeError):
            values = np.empty(0)
        if values.shape != (len(actions), 2) or not np.isfinite(values).all():
            self._explain_bad_values(actions)
        commands[[self._agent_index[a] for a in actions]] = values
        return commands

    def _explain_bad_keys(self, actions: dict[str, Any]) -> NoReturn:
        for agent in actions:
            if agent not in self._live:
                state = "unknown" if agent not in self._agent_index else "not live"
                raise ValueError(
                    f"action for {state} agent {agent!r}: live agents are {self.agents}"
                )
        missing = sorted(self._live.difference(actions))
        raise ValueError(f"no action for live agents {missing}")

    def _explain_bad_values(
        self, actions: dict[str, Any], shape: tuple[int, ...] | None = None
    ) -> NoReturn:
        if shape is not None and shape[:1] != (len(self.agents),):
            raise ValueError(
                f"actions have shape {shape}: expected ({len(self.agents)}, 2), one row per live "
                f"agent {self.agents}"
            )
        for agent, action in actions.items():
            value = np.asarray(action, dtype=float)
            if value.shape != (2,):
                raise ValueError(
                    f"action of {agent} has shape {value.shape}: expected (2,) in [-1, 1]"
                )
            if not np.all(np.isfinite(value)):
                raise ValueError(f"action of {agent} is not finite: {value.tolist()}")
        raise ValueError(f"actions must be finite pairs, one per live agent {self.agents}")

    def _handle_arrivals(self, arrived: np.ndarray) -> None:
        """Park arrived robots, or give them their next goal when roaming."""
        self._goals_reached += arrived
        if self.config.finish_mode != "roam":
            self._parked |= arrived
            return
        pool = self.spec.waypoint_pool
        if pool is None:
            self._leg += arrived
            legs = self._waypoints.shape[1]
            self._goals = self._waypoints[np.arange(self.num_robots), self._leg % legs].copy()
            return
        goals = self._goals.copy()
        for i in np.flatnonzero(arrived):  # in index order, each from the seeded dispatch stream
            taken = np.hypot(*(pool[:, None, :] - goals[None, :, :]).transpose(2, 0, 1)) < 1e-9
            free = np.flatnonzero(~taken.any(axis=1))
            goals[i] = pool[free[self._dispatch_rng.integers(len(free))]]
        self._goals = goals

    def _deactivate(self, robot: int) -> None:
        self._active[robot] = False
        self._world.disable(robot)

    def _goal_distances(self) -> np.ndarray:
        delta = self._goals - self._poses[:, :2]
        return np.asarray(np.hypot(delta[:, 0], delta[:, 1]))

    # ------------------------------------------------------------------ sensing
    def _snapshot(self) -> None:
        """Copy the world's poses, velocities and turn rates once per step, for all readers."""
        world = self._world
        self._poses = world.poses
        self._velocities = world.velocities
        self._turn_rates = world.turn_rates

    def _sense(self) -> None:
        """Sonar and perceived neighbours for every robot, from the step's snapshot."""
        world = self._world
        poses = self._poses
        visible = self._active
        near = near_pairs(poses[:, :2], visible, self._sense_cutoff_m)
        self._sonar_m = self._sonar.scan(
            poses, near[0], near[1], self._wall_rows, self._corners, self._radius_m,
            self._sensor_rng,
        )  # fmt: skip
        self._neighbors: PerceivedNeighbors = self._perception.perceive(
            poses[:, :2], self._velocities, self._radii, near, self.spec.walls, self._sensor_rng
        )
        frame = obs_encoding.encode_frames(
            self.config,
            self._sonar_m,
            poses,
            self._velocities,
            self._turn_rates,
            self._goals,
            world.limits.max_speed_mps,
            world.limits.max_turn_rate_radps,
            self._neighbors.table,
            self._neighbors.counts,
        )
        stack = self.config.observation.frame_stack
        if stack == 1:
            self._frames = frame
        elif self._frames is None:
            self._frames = np.tile(frame, (1, stack))
        else:
            width = frame.shape[1]
            self._frames = np.concatenate((self._frames[:, width:], frame), axis=1)

    def _observations(self, agents: list[str]) -> dict[str, np.ndarray]:
        assert self._frames is not None
        return {agent: self._frames[self._agent_index[agent]] for agent in agents}

    def robot_observation(self, agent: str) -> RobotObservation:
        """The structured observation of one robot, for scripted policies.

        It holds only what that robot senses or knows of itself: odometry, goal, sonar, the
        perceived neighbours, the known walls within ``perception.wall_range_m`` and the flat RL
        vector of the same step.
        """
        i = self._check_agent(agent)
        return self._batch(np.array([i]), (agent,)).row(0)

    def robot_observations(self) -> dict[str, RobotObservation]:
        """Structured observations of every live agent."""
        batch = self.observation_batch()
        return {agent: batch.row(k) for k, agent in enumerate(batch.agents)}

    def observation_batch(self) -> ObservationBatch:
        """The live agents' structured observations stacked row by row (for batched policies)."""
        rows = np.array([self._agent_index[a] for a in self.agents], dtype=np.int64)
        return self._batch(rows, tuple(self.agents))

    def _batch(self, rows: np.ndarray | slice, agents: tuple[str, ...]) -> ObservationBatch:
        """Fresh arrays (never views of env state) for the robots ``rows``."""
        assert self._frames is not None
        if agents == self._all_agents:
            rows = slice(None)  # every robot in order: plain copies instead of gathers
        limits = self._world.limits
        walls = self.spec.walls
        if len(walls):
            distances = point_segment_distance(self._poses[rows, :2], walls)
            near = distances <= self.config.perception.wall_range_m
        else:
            near = np.zeros((len(agents), 0), dtype=bool)
        return ObservationBatch(
            agents=agents,
            time_s=self._step_count * self.config.sim.dt_s,
            positions_world=self._poses[rows, :2].copy(),
            headings_rad=self._poses[rows, 2].copy(),
            velocities_world=self._velocities[rows].copy(),
            turn_rates_radps=self._turn_rates[rows].copy(),
            goals_world=self._goals[rows].copy(),
            at_goal=self._parked[rows] | (self._distances[rows] <= self.config.goal_tolerance_m),
            sonar_ranges_m=self._sonar_m[rows].copy(),
            neighbors=self._neighbors.table[rows].copy(),
            neighbor_counts=self._neighbors.counts[rows].copy(),
            walls=walls,
            walls_near=near,
            radii_m=self._radii[rows].copy(),
            footprints_body_m=np.tile(self._footprint, (len(agents), 1)),
            max_speeds_mps=limits.max_speed_mps[rows].copy(),
            max_turn_rates_radps=limits.max_turn_rate_radps[rows].copy(),
            max_accels_mps2=limits.max_accel_mps2[rows].copy(),
            max_turn_accels_radps2=limits.max_turn_accel_radps2[rows].copy(),
            drive=self.config.robot.drive,
            dt_s=self.config.sim.dt_s,
            flat=self._frames[rows].copy(),
        )

    # ------------------------------------------------------------------ metrics and rendering
    @property
    def episode_setup(self) -> EpisodeSetup:
        """The static facts of the current episode that the metrics use (for episode logs)."""
        return self._metrics.setup

    def episode_summary(self) -> dict[str, Any]:
        """The episode's metrics so far (the same numbers for every policy)."""
        return dict(self._metrics.summary())

    def render(self) -> np.ndarray | None:
        """Draw the scene: ``rgb_array`` returns an ``(H, W, 3)`` image, ``human`` a window."""
        if self.render_mode is None:
            return None
        if self._renderer is None:
            from corca_env.envs.render import Renderer

            self._renderer = Renderer(self.render_mode, self.config.render_fps)
        return self._renderer.draw(self)

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state["_renderer"] = None  # pygame objects do not pickle; drawing restarts lazily
        return state

    def close(self) -> None:
        """Release the window, if any."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
