"""A Gymnasium single-agent view: one learning robot among robots driven by a reference policy.

For CrowdNav-style work: the learner acts through :meth:`SingleAgentEnv.step`; every other robot
gets its own policy instance from :func:`~corca_env.policies.registry.make_policy`, acting on its
own :class:`~corca_env.data_types.RobotObservation` only. Registered with Gymnasium as
``corca/<scenario>-single-v0``. No SB3 or torch import here.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np

from corca_env.envs.corca_env import CorcaParallelEnv
from corca_env.envs.factory import parallel_env
from corca_env.policies.base import Policy
from corca_env.policies.registry import make_policy
from corca_env.policies.team import policy_seeds


class SingleAgentEnv(gym.Env[np.ndarray, np.ndarray]):
    """One robot of a :class:`CorcaParallelEnv` as a Gymnasium env; the others run ``others``.

    Observation and action spaces are those of the parallel env (flat ``float32`` Box and
    ``Box(-1, 1, (2,))``). The reward, termination and truncation are the learner's. With
    ``finish_mode: park`` the episode ends when every robot has arrived (or at the time limit);
    with ``remove`` it ends when the learner arrives. The last step's info holds the env's
    episode metrics under ``"episode_summary"`` (not ``"episode"``, which SB3's Monitor and
    Gymnasium's ``RecordEpisodeStatistics`` own); every info holds the learner's per-step flags.

    Args:
        scenario: Registered scenario name.
        learner: The learning robot's agent name.
        others: Registered policy name of the other robots (``orca``, ``goal_seek``, ...).
        others_params: Parameters of that policy's factory.
        render_mode: ``None``, ``"rgb_array"`` or ``"human"``.
        scenario_params: Scenario builder overrides.
        **overrides: :class:`~corca_env.config.EnvConfig` overrides.
    """

    metadata: dict[str, Any] = {"render_modes": ["human", "rgb_array"], "render_fps": 10}

    def __init__(
        self,
        scenario: str = "antipodal",
        learner: str = "robot_0",
        others: str = "orca",
        others_params: Mapping[str, Any] | None = None,
        render_mode: str | None = None,
        scenario_params: Mapping[str, Any] | None = None,
        **overrides: Any,
    ) -> None:
        self.env: CorcaParallelEnv = parallel_env(
            scenario, render_mode=render_mode, scenario_params=scenario_params, **overrides
        )
        if learner not in self.env.possible_agents:
            raise ValueError(f"learner={learner!r}: expected one of {self.env.possible_agents}")
        self.learner = learner
        self.others = [a for a in self.env.possible_agents if a != learner]
        self._policies: dict[str, Policy] = {
            agent: make_policy(others, **dict(others_params or {})) for agent in self.others
        }
        self.observation_space = self.env.observation_space(learner)
        self.action_space = self.env.action_space(learner)
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": self.env.metadata["render_fps"]}

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset the world and every other robot's policy (seeds derived from ``seed``)."""
        super().reset(seed=seed)
        observations, infos = self.env.reset(seed=seed, options=options)
        # Seeds for the others come from this env's own stream, so seed-then-reset() sequences
        # are reproducible as Gymnasium expects.
        stream_seed = int(self.np_random.integers(2**63))
        for policy, policy_seed in zip(
            self._policies.values(), policy_seeds(stream_seed, len(self.others)), strict=True
        ):
            policy.reset(seed=policy_seed)
        return observations[self.learner], infos[self.learner]

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """The learner's action plus the others' own decisions for one control step.

        Raises:
            RuntimeError: Before the first :meth:`reset`, or after the episode ended.
        """
        if not self.env.agents:
            raise RuntimeError(
                "step() called with no episode running: call reset() first (before the first "
                "step and after the episode ended)"
            )
        live = set(self.env.agents)
        structured = self.env.robot_observations()
        actions: dict[str, Any] = {
            agent: self._policies[agent].act(structured[agent])
            for agent in self.others
            if agent in live
        }
        actions[self.learner] = np.asarray(action, dtype=np.float64)
        observations, rewards, terminations, truncations, infos = self.env.step(actions)
        info = dict(infos[self.learner])
        info.pop("episode", None)
        terminated = terminations[self.learner]
        truncated = truncations[self.learner]
        if terminated or truncated:
            info["episode_summary"] = self.env.episode_summary()
        return observations[self.learner], rewards[self.learner], terminated, truncated, info

    def render(self) -> np.ndarray | None:
        """Render the whole scene (see :meth:`CorcaParallelEnv.render`)."""
        return self.env.render()

    def close(self) -> None:
        """Close the underlying env."""
        self.env.close()


def gym_env(
    scenario: str = "antipodal",
    learner: str = "robot_0",
    others: str = "orca",
    **kwargs: Any,
) -> SingleAgentEnv:
    """A :class:`SingleAgentEnv` of ``scenario`` (keyword arguments as its constructor's)."""
    return SingleAgentEnv(scenario, learner=learner, others=others, **kwargs)


def register_envs(scenarios: list[str]) -> None:
    """Register ``corca/<scenario>-single-v0`` with Gymnasium for every scenario name."""
    for name in scenarios:
        env_id = f"corca/{name}-single-v0"
        if env_id not in gym.registry:
            gym.register(
                id=env_id,
                entry_point="corca_env.envs.single_agent:SingleAgentEnv",
                kwargs={"scenario": name},
            )
