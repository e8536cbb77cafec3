"""SB3 callbacks: periodic deadlock-metric evaluation and a tqdm progress bar.

The evaluation goes through the project's evaluation API, so training curves and ``corca eval``
report the same numbers; the bar replaces SB3's, which needs ``rich``.
"""

from __future__ import annotations

import contextlib
import math
import random
import time
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3.common.callbacks import BaseCallback
from tqdm import tqdm

from corca_env.evaluation.rollout import EpisodeTask, run_episode
from corca_env.training.config import EvalSettings
from corca_env.training.policy import save_model


def fleet_rates(episodes: Sequence[Mapping[str, Any]]) -> dict[str, float]:
    """Success rate and per-hour contact, collision, deadlock and stall rates over episodes.

    Rates are totals over the summed simulated time, so short and long episodes weigh by time.
    """
    hours = sum(e["duration_s"] for e in episodes) / 3600.0
    successes = [e["success_rate"] for e in episodes if e["success_rate"] is not None]
    speeds = [e["mean_speed_mps"] for e in episodes if e["mean_speed_mps"] is not None]
    contacts = sum(e["robot_contacts"] + e["wall_contacts"] for e in episodes)
    return {
        "success_rate": sum(successes) / len(successes) if successes else math.nan,
        "contacts_per_hour": contacts / hours,
        "collisions_per_hour": sum(e["collisions"] for e in episodes) / hours,
        "deadlocks_per_hour": sum(e["deadlocks"] for e in episodes) / hours,
        "stalls_per_hour": sum(e["stalls"] for e in episodes) / hours,
        "group_stalls_per_hour": sum(e["group_stalls"] for e in episodes) / hours,
        "mean_speed_mps": sum(speeds) / len(speeds) if speeds else math.nan,
    }


@contextlib.contextmanager
def global_rng_preserved() -> Iterator[None]:
    """Restore Python's, numpy's and torch's global generators afterwards.

    ``PPO.load`` reseeds all three with the saved model's seed, so an evaluation that loads the
    model would otherwise change the training's later draws (weights would depend on whether
    and how often the run evaluates).
    """
    # The legacy global numpy state is saved, never drawn from: SB3 seeds it, so it is kept.
    python_state, numpy_state = random.getstate(), np.random.get_state()  # noqa: NPY002
    try:
        with torch.random.fork_rng(devices=[]):
            yield
    finally:
        random.setstate(python_state)
        np.random.set_state(numpy_state)  # noqa: NPY002


class DeadlockEvalCallback(BaseCallback):
    """Every ``settings.every_steps`` agent-steps, save the model and score it with ``sb3:PATH``.

    Episodes run through :func:`corca_env.evaluation.rollout.run_episode`, one policy instance
    per robot, exactly as ``corca eval`` runs them; the rates of :func:`fleet_rates` go to the SB3
    logger as ``eval/<key>`` (all scenarios) and ``eval/<scenario>/<key>``.

    Args:
        settings: When, where and how long to evaluate.
        scenarios: Scenarios to evaluate on.
        env: Env overrides of the evaluation episodes (the training observation and rewards).
        scenario_params: Scenario builder overrides.
        model_path: Where the evaluated model is saved (overwritten each time).
    """

    def __init__(
        self,
        settings: EvalSettings,
        scenarios: Sequence[str],
        env: Mapping[str, Any],
        scenario_params: Mapping[str, Any],
        model_path: Path,
    ) -> None:
        super().__init__()
        self.settings = settings
        self.scenarios = tuple(scenarios)
        self.env = dict(env)
        if settings.duration_s is not None:
            self.env["duration_s"] = settings.duration_s
        self.scenario_params = dict(scenario_params)
        self.model_path = model_path
        self.eval_time_s = 0.0
        self._last = 0

    def _on_step(self) -> bool:
        every = self.settings.every_steps
        if every and self.num_timesteps - self._last >= every:
            self._last = self.num_timesteps
            self.evaluate()
        return True

    def evaluate(self) -> dict[str, float]:
        """Run the evaluation now, log it and return the rates over all scenarios."""
        started = time.perf_counter()
        save_model(self.model, self.model_path)
        everything: list[dict[str, Any]] = []
        for scenario in self.scenarios:
            with global_rng_preserved():
                episodes = [
                    run_episode(self._task(scenario, k)) for k in range(self.settings.episodes)
                ]
            everything += episodes
            for key, value in fleet_rates(episodes).items():
                self.logger.record(f"eval/{scenario}/{key}", value)
        rates = fleet_rates(everything)
        for key, value in rates.items():
            self.logger.record(f"eval/{key}", value)
        self.eval_time_s += time.perf_counter() - started
        return rates

    def _task(self, scenario: str, k: int) -> EpisodeTask:
        return EpisodeTask(
            scenario=scenario,
            policy=f"sb3:{self.model_path}",
            policy_params={},
            label="sb3",
            index=k,
            seed=self.settings.seed + k,
            env=self.env,
            scenario_params=self.scenario_params,
        )


class TqdmCallback(BaseCallback):
    """A tqdm bar over agent-steps (SB3's ``progress_bar=True`` needs ``rich``)."""

    def _on_training_start(self) -> None:
        self._bar = tqdm(
            total=int(self.locals["total_timesteps"]),
            initial=self.model.num_timesteps,
            unit="step",
            unit_scale=True,
            dynamic_ncols=True,
        )

    def _on_step(self) -> bool:
        self._bar.update(self.training_env.num_envs)
        return True

    def _on_training_end(self) -> None:
        self._bar.close()
