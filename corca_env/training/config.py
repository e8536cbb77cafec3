"""Strict training configuration: rl-zoo3-style YAML blocks keyed by scenario, frozen dataclasses.

A file such as ``configs/train/ppo.yaml`` holds a ``default:`` block and one block per scenario;
the scenario's block is merged onto ``default`` and then command-line ``--set`` overrides, and the
result is checked by :func:`corca_env.config.from_dict` (unknown keys name their dotted path).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from corca_env.config import (
    ConfigError,
    EnvConfig,
    ObservationConfig,
    RewardConfig,
    deep_merge,
    from_dict,
    load_yaml,
    parse_yaml,
    require,
    to_dict,
)
from corca_env.envs.factory import resolve_config
from corca_env.scenarios.registry import scenario_params
from corca_env.training.copies import EnvSpec


@dataclass(frozen=True)
class PPOParams:
    """SB3 PPO hyperparameters (names as in ``stable_baselines3.PPO``; ``n_steps`` per slot)."""

    learning_rate: float = 3e-4
    n_steps: int = 256
    batch_size: int = 1024
    n_epochs: int = 5
    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    ent_coef: float = 0.0
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    log_std_init: float = -0.5
    net_arch: tuple[int, ...] = (64, 64)

    def __post_init__(self) -> None:
        require(self.learning_rate > 0, "ppo.learning_rate", self.learning_rate, "a value > 0")
        require(self.n_steps >= 2, "ppo.n_steps", self.n_steps, "an integer >= 2")
        require(self.batch_size >= 2, "ppo.batch_size", self.batch_size, "an integer >= 2")
        require(self.n_epochs >= 1, "ppo.n_epochs", self.n_epochs, "an integer >= 1")
        require(0 < self.gamma <= 1, "ppo.gamma", self.gamma, "0 < gamma <= 1")
        require(len(self.net_arch) >= 1, "ppo.net_arch", self.net_arch, "at least one layer")


@dataclass(frozen=True)
class EvalSettings:
    """The periodic evaluation of :class:`~corca_env.training.callbacks.DeadlockEvalCallback`.

    Attributes:
        every_steps: Evaluate every this many agent-steps (0 = never).
        scenarios: Scenarios evaluated (empty: the training scenario).
        episodes: Episodes per scenario, seeds ``seed``, ``seed + 1`` ...
        seed: First evaluation seed (kept apart from training seeds).
        duration_s: Simulated length of each evaluation episode (``None``: the scenario's).
    """

    every_steps: int = 0
    scenarios: tuple[str, ...] = ()
    episodes: int = 2
    seed: int = 10_000
    duration_s: float | None = None

    def __post_init__(self) -> None:
        require(self.every_steps >= 0, "eval.every_steps", self.every_steps, "an integer >= 0")
        require(self.episodes >= 1, "eval.episodes", self.episodes, "an integer >= 1")


@dataclass(frozen=True)
class TrainConfig:
    """One training run.

    Attributes:
        scenario: Training scenario (also the YAML block used).
        mix: Further scenarios; copy ``c`` runs ``(scenario, *mix)[c % (1 + len(mix))]``.
        scenario_params: Scenario builder overrides of every copy and evaluation scenario (so
            only keys that all of them accept, such as ``num_robots``).
        copy_params: Further builder overrides per copy: entry ``c`` is merged onto
            ``scenario_params`` for copy ``c`` only (e.g. a two-robot corridor beside the
            eight-robot one); at most ``n_envs`` entries, missing ones are empty.
        env: Other :class:`~corca_env.config.EnvConfig` overrides (``finish_mode``, ...).
        observation: Flat observation: sonar only (``neighbors: 0``) or with neighbours; stacking.
        reward: Reward-term weights.
        seed: Seed of SB3 (torch, action noise) and of the env copies (copy ``c``: ``seed + c``).
        total_timesteps: Agent-steps to train (robots x control steps, summed over copies).
        n_envs: Env copies (each contributes one slot per robot).
        subprocess: Step each copy in its own process.
        torch_threads: ``torch.set_num_threads`` before the model is built.
        checkpoint_every: Save a checkpoint every this many agent-steps.
        ppo: PPO hyperparameters.
        eval: Periodic evaluation.
        init_from: A ``model.zip`` whose policy weights start this run (a curriculum stage:
            fresh optimizer and step count, this config's envs, rewards and hyperparameters);
            its observation and action spaces and ``ppo.net_arch`` must match. ``None``: new
            weights from ``seed``.
    """

    scenario: str = "random_arena"
    mix: tuple[str, ...] = ()
    scenario_params: Mapping[str, Any] = field(default_factory=dict)
    copy_params: tuple[Mapping[str, Any], ...] = ()
    env: Mapping[str, Any] = field(default_factory=dict)
    observation: ObservationConfig = field(default_factory=ObservationConfig)
    reward: RewardConfig = field(default_factory=RewardConfig)
    seed: int = 0
    total_timesteps: int = 1_000_000
    n_envs: int = 1
    subprocess: bool = False
    torch_threads: int = 1
    checkpoint_every: int = 100_000
    ppo: PPOParams = field(default_factory=PPOParams)
    eval: EvalSettings = field(default_factory=EvalSettings)
    init_from: str | None = None

    def __post_init__(self) -> None:
        require(self.total_timesteps >= 1, "total_timesteps", self.total_timesteps, ">= 1")
        require(self.n_envs >= 1, "n_envs", self.n_envs, "an integer >= 1")
        require(
            len(self.copy_params) <= self.n_envs,
            "copy_params",
            list(self.copy_params),
            f"at most n_envs={self.n_envs} entries, one per env copy",
        )
        require(self.torch_threads >= 1, "torch_threads", self.torch_threads, ">= 1")
        require(self.checkpoint_every >= 1, "checkpoint_every", self.checkpoint_every, ">= 1")
        if self.init_from is not None:
            require(
                Path(self.init_from).is_file(),
                "init_from",
                self.init_from,
                "an existing model.zip (run the stage that writes it first, or set init_from)",
            )
        for key in ("observation", "reward"):
            require(key not in self.env, f"env.{key}", self.env.get(key), f"the top-level {key}")

    def env_overrides(self) -> dict[str, Any]:
        """The env overrides of every copy: ``env`` plus observation and reward."""
        return {
            **self.env,
            "observation": to_dict(self.observation),
            "reward": to_dict(self.reward),
        }

    def env_specs(self) -> list[EnvSpec]:
        """One :class:`EnvSpec` per copy, cycling over ``(scenario, *mix)``."""
        names = (self.scenario, *self.mix)
        return [
            EnvSpec(names[c % len(names)], self.env_overrides(), self.copy_scenario_params(c))
            for c in range(self.n_envs)
        ]

    def copy_scenario_params(self, copy: int) -> dict[str, Any]:
        """The builder overrides of copy ``copy``: ``scenario_params`` plus its ``copy_params``."""
        extra = self.copy_params[copy] if copy < len(self.copy_params) else {}
        return deep_merge(self.scenario_params, extra)

    def env_config(self) -> EnvConfig:
        """The resolved env config of the first copy (checks every override strictly)."""
        return resolve_config(self.scenario, self.scenario_params, **self.env_overrides())


def parse_set(items: Sequence[str]) -> dict[str, Any]:
    """``["ppo.n_steps=128", "mix=[crossing]"]`` -> nested overrides (values parsed as YAML)."""
    result: dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key:
            raise ConfigError(f"--set {item!r}: expected KEY=VALUE (dotted key)")
        nested: Any = parse_yaml(text)
        for part in reversed(key.split(".")):
            nested = {part: nested}
        result = deep_merge(result, nested)
    return result


def load_train_config(
    path: str | Path, block: str, overrides: Mapping[str, Any] | None = None
) -> TrainConfig:
    """The ``default`` block of ``path`` merged with its ``block`` block and ``overrides``.

    A block trains the scenario it is named after unless it names one (``scenario: ...``), so
    one scenario can have several blocks, such as the stages of a curriculum.
    """
    blocks = load_yaml(path)
    data = deep_merge(blocks.get("default", {}), blocks.get(block, {}))
    data = deep_merge({"scenario": block, **data}, overrides or {})
    config = from_dict(TrainConfig, data)
    config.env_config()
    for name in config.mix:
        resolve_config(name, config.scenario_params, **config.env_overrides())
    for c, spec in enumerate(config.env_specs()):  # every copy's own overrides, strictly
        try:
            resolved = resolve_config(spec.scenario, spec.scenario_params, **config.env_overrides())
            scenario_params(resolved.scenario)
        except ConfigError as err:
            raise ConfigError(f"copy {c} ({spec.scenario}, copy_params): {err}") from None
    return config
