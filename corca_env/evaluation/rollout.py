"""One episode of any policy in the env, decentralized: each robot acts on its own observation."""

from __future__ import annotations

import time
from collections.abc import Mapping
from contextlib import AbstractContextManager, closing, nullcontext
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from corca_env.envs.corca_env import CorcaParallelEnv
from corca_env.envs.factory import parallel_env
from corca_env.metrics import EpisodeLogWriter
from corca_env.policies.team import make_team, policy_seeds


@dataclass(frozen=True)
class EpisodeTask:
    """Everything needed to run one episode in a fresh process.

    Attributes:
        scenario: Registered scenario name.
        policy: Registered policy name.
        policy_params: Parameters of the policy factory.
        label: Policy label in reports.
        index: Episode number within its policy's series.
        seed: ``reset`` seed; policy ``i`` is reset with a seed derived from it.
        env: Env config overrides.
        scenario_params: Scenario builder overrides.
        log_path: Where to write the full episode log (``None``: no log).
        trajectory_stride: Keep every n-th position for the trajectory plot (0: none).
    """

    scenario: str
    policy: str
    policy_params: Mapping[str, Any]
    label: str
    index: int
    seed: int
    env: Mapping[str, Any] = field(default_factory=dict)
    scenario_params: Mapping[str, Any] = field(default_factory=dict)
    log_path: str | None = None
    trajectory_stride: int = 0


def _log_writer(
    task: EpisodeTask, env: CorcaParallelEnv
) -> AbstractContextManager[EpisodeLogWriter | None]:
    if task.log_path is None:
        return nullcontext()
    return EpisodeLogWriter(task.log_path, env.episode_setup, env.config.monitor)


def run_episode(task: EpisodeTask) -> dict[str, Any]:
    """Run one episode to its end and return its summary with the task's identity.

    Each robot gets its own controller (see :mod:`corca_env.policies.team`), reset with its own
    seed, acting only on its own row of the observation batch.
    """
    env = parallel_env(task.scenario, scenario_params=task.scenario_params, **task.env)
    env.reset(seed=task.seed)
    team = make_team(task.policy, **task.policy_params)
    team.reset(dict(zip(env.agents, policy_seeds(task.seed, len(env.agents)), strict=True)))
    trajectory: list[list[list[float]]] = []
    started = time.perf_counter()
    steps = 0
    with closing(env), _log_writer(task, env) as writer:
        while env.agents:
            batch = env.observation_batch()
            env.step_array(team.act_batch(batch))
            steps += 1
            if writer is not None:
                writer.write(env.last_record)
            if task.trajectory_stride and steps % task.trajectory_stride == 0:
                trajectory.append(np.round(env.last_record.positions_world, 3).tolist())
    result: dict[str, Any] = {
        "policy": task.label,
        "scenario": task.scenario,
        "episode": task.index,
        "seed": task.seed,
        "steps": steps,
        "wall_time_s": time.perf_counter() - started,
        **env.episode_summary(),
    }
    if trajectory:
        result["trajectory"] = trajectory
    return result
