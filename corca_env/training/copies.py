"""One env copy as a block of SB3 slots, in process or behind a pipe (no SB3 or torch import).

A :class:`CopyRunner` turns one :class:`~corca_env.envs.corca_env.CorcaParallelEnv` into arrays
with one row per robot, in SB3's ``VecEnv`` conventions: ``done = terminated or truncated``,
``info["TimeLimit.truncated"]`` only for truncation, ``info["terminal_observation"]`` on done and
an automatic reset once every agent of the copy is done. Kept free of SB3 so that subprocess
workers start without importing torch.

``remove`` mode: a robot that finishes early reports ``done=True`` once (with its terminal
observation); afterwards its slot returns zeros as observation, reward 0 and ``done=False`` until
the copy resets, and at that reset it reports ``done=True`` with a zero terminal observation,
``TimeLimit.truncated=False`` and ``info["filler"] = True``, so that no value is bootstrapped
from the filler into the next episode. The filler transitions carry zero reward, but not zero
advantage: GAE gives them ``(gamma - 1) * V(0)`` each, so they still nudge the value of the zero
observation (and a little the policy). Keeping the slot alive keeps ``num_envs`` fixed, as SB3
needs; masking fillers out would need a custom rollout buffer.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from multiprocessing.connection import Connection
from typing import Any

import numpy as np

from corca_env.envs.corca_env import CorcaParallelEnv
from corca_env.envs.factory import parallel_env
from corca_env.sim import step_infos

StepArrays = tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]
"""Observations ``(R, D)``, rewards ``(R,)``, dones ``(R,)`` and one info dict per robot."""


@dataclass(frozen=True)
class EnvSpec:
    """Plain data that builds one env copy (picklable, for subprocess workers).

    Attributes:
        scenario: Registered scenario name.
        env: :class:`~corca_env.config.EnvConfig` overrides.
        scenario_params: Scenario builder overrides.
    """

    scenario: str
    env: Mapping[str, Any] = field(default_factory=dict)
    scenario_params: Mapping[str, Any] = field(default_factory=dict)

    def build(self) -> CorcaParallelEnv:
        """A fresh env of this spec."""
        return parallel_env(self.scenario, scenario_params=self.scenario_params, **self.env)


class CopyRunner:
    """Steps one env copy with an ``(R, 2)`` action array; resets it when all agents are done."""

    def __init__(self, spec: EnvSpec) -> None:
        self.env = spec.build()
        self.agents = list(self.env.possible_agents)
        self.num_slots = len(self.agents)
        self._slot = {agent: i for i, agent in enumerate(self.agents)}
        self._zeros = np.zeros(self.env.observation_space(self.agents[0]).shape, np.float32)
        self._episodic = self.env.config.finish_mode != "roam"
        self._pending_seed: int | None = None
        self._returns = np.zeros(self.num_slots)
        self._lengths = np.zeros(self.num_slots, dtype=np.int64)
        self._started = time.perf_counter()

    def seed(self, seed: int | None) -> None:
        """Use ``seed`` at the next reset (later automatic resets continue its stream)."""
        self._pending_seed = seed

    def reset(self) -> np.ndarray:
        """Start a new episode and return the ``(R, D)`` observations."""
        observations, _ = self.env.reset(seed=self._pending_seed)
        self._pending_seed = None
        self._returns[:] = 0.0
        self._lengths[:] = 0
        self._started = time.perf_counter()
        return np.stack([observations[a] for a in self.agents])

    def step(self, actions: np.ndarray) -> StepArrays:
        """One control step of every live robot (see the module docstring for finished ones)."""
        env = self.env
        n = self.num_slots
        if len(env.agents) == n:
            step = env.step_array(actions)
        else:
            step = env.step_array(actions[[self._slot[a] for a in env.agents]])
        dones = step.terminated | step.truncated
        if len(env.agents) == n:  # nobody finished: the observations as they are
            next_obs = step.observations
        else:
            kept = step.acted[:, None] & ~dones[:, None]
            next_obs = np.where(kept, step.observations, self._zeros)
        rewards = step.rewards.astype(np.float32)
        self._returns += step.rewards
        self._lengths += step.acted
        acted = step.acted.tolist()
        infos = step_infos(step)
        for info, truncated in zip(infos, step.truncated.tolist(), strict=True):
            if info:
                info["TimeLimit.truncated"] = truncated
        for i in np.flatnonzero(dones).tolist():
            info = infos[i]
            info["terminal_observation"] = step.observations[i]
            info["episode"] = self._episode_stats(i)
            if self._episodic:
                info["is_success"] = info["at_goal"]
        if not env.agents:
            summary = env.episode_summary()
            for i in range(n):
                if acted[i]:
                    infos[i]["episode_summary"] = summary
                else:
                    dones[i] = True
                    infos[i] = {"terminal_observation": self._zeros.copy(), "filler": True}
                    infos[i]["TimeLimit.truncated"] = False
            next_obs = self.reset()
        return next_obs.astype(np.float32, copy=False), rewards, dones, infos

    def _episode_stats(self, slot: int) -> dict[str, float]:
        """SB3 Monitor-style ``{"r", "l", "t"}`` of one robot's finished episode."""
        return {
            "r": round(float(self._returns[slot]), 6),
            "l": int(self._lengths[slot]),
            "t": round(time.perf_counter() - self._started, 6),
        }


def worker(remote: Connection, parent_remote: Connection, spec: EnvSpec) -> None:
    """Subprocess loop serving one :class:`CopyRunner` over a pipe until ``close``."""
    parent_remote.close()
    runner = CopyRunner(spec)
    try:
        while True:
            command, data = remote.recv()
            if command == "step":
                remote.send(runner.step(data))
            elif command == "reset":
                remote.send(runner.reset())
            elif command == "seed":
                runner.seed(data)
                remote.send(None)
            elif command == "get_attr":
                remote.send(getattr(runner.env, data))
            elif command == "set_attr":
                setattr(runner.env, data[0], data[1])
                remote.send(None)
            elif command == "env_method":
                name, args, kwargs = data
                remote.send(getattr(runner.env, name)(*args, **kwargs))
            elif command == "close":
                runner.env.close()
                remote.send(None)
                break
            else:
                raise ValueError(f"unknown command {command!r}")
    except (EOFError, KeyboardInterrupt):
        pass
    finally:
        remote.close()
