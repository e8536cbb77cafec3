"""The PettingZoo parallel environment: a thin adapter over the simulation core."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from corca_env.config import EnvConfig
from corca_env.data_types import EpisodeSetup, ObservationBatch, RobotObservation
from corca_env.envs.actions import validate_action_array, validate_action_dict
from corca_env.envs.observation import observation_space
from corca_env.scenarios import ScenarioSpec
from corca_env.sim import Episode, Frame, StepArrays, step_infos


class CorcaParallelEnv(ParallelEnv):
    """Pioneer 3-AT robots with sonar sharing a walled space, each driving to its goals.

    ## Description
    ``N`` robots (8 by default) of the Pioneer 3-AT footprint (0.626 x 0.505 m box, 12 kg) move in
    a pymunk world of static walls. Every control step (0.1 s, split into physics substeps) each
    robot's action is tracked as a drive set-point under the acceleration bounds. Contacts are
    physical and recorded as events; a deadlock monitor scores halts, deadlocks and collisions
    the same way for any policy. This class is the PettingZoo adapter (names, validation, dicts,
    spaces, rendering) over the index-based simulation core :class:`~corca_env.sim.Episode`.

    ## Agents
    ``robot_0`` ... ``robot_{N-1}``.

    ## Observation Space
    A flat ``float32`` Box, see :mod:`corca_env.sim.encoding` for the layout: 16 normalized
    sonar ranges, goal distance and bearing in the body frame, own speeds; optionally the nearest
    perceived neighbours and frame stacking. :meth:`robot_observation` gives the structured
    :class:`RobotObservation` that scripted policies use.

    ## Action Space
    ``Box(-1, 1, (2,), float32)``. ``diff``: ``(v, w)`` scaled by the speed and turn-rate limits;
    ``omni``: body-frame ``(vx, vy)`` scaled by the speed limit, norm capped at it. Finite actions
    outside the box are clipped; non-finite actions, wrong shapes and unknown agents raise
    ``ValueError``. In ``park`` mode an arrived robot's action is ignored (it brakes to a stop); in
    ``hold`` mode it is applied (the robot keeps acting on its own observation).

    ## Rewards
    A weighted sum of named terms, each reported in ``infos[agent]["reward_terms"]``: progress
    (metres closer to the goal), arrival (once per goal), collision (per new contact), time (per
    step), halt (per step while halted), passing (per step, oncoming robots passed on the
    right count up, on the left down; off by default), clearance (per step while the nearest
    sonar echo is inside ``clearance_m``; off by default) and touching (per step in contact with
    another robot; off by default); weights in ``EnvConfig.reward`` (:mod:`corca_env.sim.rewards`).

    ## Starting State
    Starts, goals and the goal schedule come from the scenario, built from ``reset(seed)``'s
    generator; the same seed gives the same episode, bit for bit.

    ## Episode End
    ``park`` and ``hold``: all agents terminate together once every robot has arrived.
    ``remove``: each agent terminates on arrival and leaves the world. ``roam``: robots get their
    next waypoint on arrival and never terminate (in ``roaming``, a waypoint of the set that no
    robot is heading for, drawn from the seeded generator). All agents are truncated after
    ``max_cycles`` steps if set, else at ``duration_s`` (default: the scenario's).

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
        if config is not None and not isinstance(config, EnvConfig):
            raise TypeError(f"config must be an EnvConfig or None, got {type(config).__name__}")
        self.config = EnvConfig() if config is None else config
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
        self.core = Episode(self.config)
        self.num_robots = self.core.num_robots
        self.possible_agents = [f"robot_{i}" for i in range(self.num_robots)]
        self.agents: list[str] = []
        self._agent_index = {agent: i for i, agent in enumerate(self.possible_agents)}
        self._all_agents = tuple(self.possible_agents)
        self._all_rows = np.arange(self.num_robots)
        self._all_rows.flags.writeable = False
        self._observation_space = observation_space(self.config)
        self._action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.observation_spaces = dict.fromkeys(self.possible_agents, self._observation_space)
        self.action_spaces = dict.fromkeys(self.possible_agents, self._action_space)
        self._renderer: Any = None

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

    @property
    def spec(self) -> ScenarioSpec:
        """The current episode's scenario (walls, starts, goal schedule)."""
        return self.core.spec

    @property
    def last_record(self) -> Any:
        """The last step as the metrics saw it (:class:`~corca_env.data_types.StepRecord`)."""
        return self.core.last_record

    # ------------------------------------------------------------------ episode lifecycle
    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        """Start an episode; ``seed`` reseeds every generator, ``None`` continues the stream."""
        self.core.reset(seed)
        self.agents = list(self.possible_agents)
        frames = self.core.flat_observations
        observations = {agent: frames[i] for i, agent in enumerate(self.agents)}
        if self._renderer is not None:
            self._renderer.reset()
        if self.render_mode == "human":
            self.render()
        return observations, {a: {} for a in self.agents}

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
        agents = self.agents
        values = validate_action_dict(actions, agents)  # robot order
        if len(agents) == self.num_robots:  # everyone acts: the validated array as it is
            commands = values
        else:
            commands = np.zeros((self.num_robots, 2))
            commands[self.core.live] = values
        step = self._advance(commands)
        infos_list = step_infos(step)
        if len(agents) == self.num_robots:  # row i is agents[i]: zip, no index lookups
            observations = dict(zip(agents, step.observations, strict=True))
            rewards = dict(zip(agents, step.rewards.tolist(), strict=True))
            terminated = dict(zip(agents, step.terminated.tolist(), strict=True))
            truncated = dict(zip(agents, step.truncated.tolist(), strict=True))
            infos = dict(zip(agents, infos_list, strict=True))
        else:
            rows = np.flatnonzero(step.acted).tolist()
            observations = _pick(agents, rows, list(step.observations))
            rewards = _pick(agents, rows, step.rewards.tolist())
            terminated = _pick(agents, rows, step.terminated.tolist())
            truncated = _pick(agents, rows, step.truncated.tolist())
            infos = _pick(agents, rows, infos_list)
        if not self.agents:
            summary = self.episode_summary()
            for info in infos.values():
                info["episode"] = summary
        return observations, rewards, terminated, truncated, infos

    def step_array(self, actions: np.ndarray) -> StepArrays:
        """:meth:`step` for array consumers: the same dynamics, arrays instead of dicts.

        Args:
            actions: ``(len(agents), 2)``, row ``i`` for ``agents[i]``.

        Raises:
            ValueError: On a wrong shape or a non-finite action (naming the agent).
        """
        if not self.agents:
            raise RuntimeError("step_array() called with no live agents: call reset() first")
        values = validate_action_array(actions, self.agents)  # a fresh array
        if len(values) == self.num_robots:
            return self._advance(values)
        commands = np.zeros((self.num_robots, 2))
        commands[self.core.live] = values  # agents are listed in robot order
        return self._advance(commands)

    def _advance(self, commands: np.ndarray) -> StepArrays:
        step = self.core.advance(commands)
        if self.core.live_changed:
            self.agents = [self.possible_agents[i] for i in np.flatnonzero(self.core.live)]
        if self.render_mode == "human":
            self.render()
        return step

    # ------------------------------------------------------------------ observations
    def robot_observation(self, agent: str) -> RobotObservation:
        """The structured observation of one robot, for scripted policies (its own view only)."""
        i = self._check_agent(agent)
        return self.core.observation_batch(np.array([i]), (agent,)).row(0)

    def robot_observations(self) -> dict[str, RobotObservation]:
        """Structured observations of every live agent."""
        batch = self.observation_batch()
        return {agent: batch.row(k) for k, agent in enumerate(batch.agents)}

    def observation_batch(self) -> ObservationBatch:
        """The live agents' structured observations stacked row by row (for batched policies)."""
        if len(self.agents) == self.num_robots:  # everyone, in order
            return self.core.observation_batch(self._all_rows, self._all_agents)
        rows = np.array([self._agent_index[a] for a in self.agents], dtype=np.int64)
        return self.core.observation_batch(rows, tuple(self.agents))

    # ------------------------------------------------------------------ metrics and rendering
    @property
    def episode_setup(self) -> EpisodeSetup:
        """The static facts of the current episode that the metrics use (for episode logs)."""
        return self.core.setup

    def episode_summary(self) -> dict[str, Any]:
        """The episode's metrics so far (the same numbers for every policy)."""
        return self.core.summary()

    def frame(self) -> Frame:
        """A snapshot of the world for drawing and inspection (the truth: not for policies)."""
        return self.core.frame()

    def render(self) -> np.ndarray | None:
        """Draw the scene: ``rgb_array`` returns an ``(H, W, 3)`` image, ``human`` a window."""
        if self.render_mode is None:
            return None
        if self._renderer is None:
            from corca_env.envs.render import Renderer

            self._renderer = Renderer(self.render_mode, self.config.render_fps)
        return self._renderer.draw(self.core.frame())

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state["_renderer"] = None  # pygame objects do not pickle; drawing restarts lazily
        return state

    def close(self) -> None:
        """Release the window, if any."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


def _pick(agents: list[str], rows: list[int], values: list[Any]) -> dict[str, Any]:
    """``{agents[k]: values[rows[k]]}``: the acting agents' entries of a per-robot list."""
    return {agent: values[i] for agent, i in zip(agents, rows, strict=True)}
