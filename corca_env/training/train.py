"""``corca train``: PPO with one set of parameters shared by every robot of every env copy.

Run folder: ``config.yaml`` (resolved :class:`TrainConfig`), ``env_config.yaml`` (resolved env of
the first copy), ``command.txt``, ``tb/`` (TensorBoard), ``checkpoints/``, ``model.zip``,
``timing.json`` (throughput and the env's share of wall time) and ``learning_curve.png``.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import shlex
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import torch
import yaml
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback

from corca_env.atomic import atomic_write
from corca_env.config import ConfigError, configs_dir, deep_merge, from_dict, load_yaml, to_dict
from corca_env.training.callbacks import DeadlockEvalCallback, TqdmCallback
from corca_env.training.config import TrainConfig, load_train_config, parse_set
from corca_env.training.curves import plot_learning_curve
from corca_env.training.policy import LAYOUT_ATTRIBUTE, layout, save_model
from corca_env.training.vec_env import CorcaVecEnv


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``corca train`` and ``train/train_ppo.py``."""
    parser = argparse.ArgumentParser(prog="corca train", description=__doc__)
    parser.add_argument(
        "--trainer",
        choices=("sb3", "rllib"),
        default="sb3",
        help="sb3 (this trainer) or rllib (RLlib PPO, the rllib extra: --trainer rllib --help)",
    )
    parser.add_argument("--config", default=str(configs_dir() / "train" / "ppo.yaml"))
    parser.add_argument(
        "--scenario",
        default="random_arena",
        help="YAML block; trains the scenario of that name unless the block names its own",
    )
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="dotted override, value parsed as YAML (ppo.n_steps=128)")  # fmt: skip
    parser.add_argument("--seed", type=int)
    parser.add_argument("--total-timesteps", type=int, dest="total_timesteps")
    parser.add_argument("--n-envs", type=int, dest="n_envs", help="env copies")
    parser.add_argument("--subprocess", action=argparse.BooleanOptionalAction, default=None)
    parser.add_argument("--torch-threads", type=int, dest="torch_threads")
    parser.add_argument("--out", help="run folder (default runs/train/<block>_seed<seed>)")
    parser.add_argument(
        "--resume", help="checkpoint .zip: continue its run (config.yaml) up to total_timesteps"
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    return parser


def _resolve(args: argparse.Namespace) -> tuple[TrainConfig, Path]:
    """The run's config and folder from the YAML (or the resumed run's config.yaml) and flags."""
    overrides: dict[str, Any] = parse_set(args.set)
    for key in ("seed", "total_timesteps", "n_envs", "subprocess", "torch_threads"):
        if getattr(args, key) is not None:
            overrides[key] = getattr(args, key)
    if args.resume:
        run = Path(args.out) if args.out else Path(args.resume).resolve().parent.parent
        saved = run / "config.yaml"
        if not saved.exists():
            raise ConfigError(f"--resume: no config.yaml in {run} (pass --out RUN_FOLDER)")
        config = from_dict(TrainConfig, deep_merge(load_yaml(saved), overrides))
        return config, run
    config = load_train_config(args.config, args.scenario, overrides)
    run = Path(args.out or f"runs/train/{args.scenario}_seed{config.seed}")
    if (run / "config.yaml").exists():
        raise ConfigError(f"{run} already holds a run: pass another --out or --resume")
    return config, run


def _model(config: TrainConfig, env: CorcaVecEnv, run: Path, resume: str | None) -> PPO:
    """A new PPO (shared MLP policy), or the resumed checkpoint bound to ``env``."""
    if resume:
        model = PPO.load(resume, env=env, device="cpu", tensorboard_log=str(run / "tb"))
        model._last_obs = None  # reset the fresh copies at learn()
        model.set_random_seed(config.seed + model.num_timesteps)
        return model
    ppo = to_dict(config.ppo)
    policy_kwargs = {"net_arch": ppo.pop("net_arch"), "log_std_init": ppo.pop("log_std_init")}
    model = PPO(
        "MlpPolicy",
        env,
        policy_kwargs=policy_kwargs,
        seed=config.seed,
        tensorboard_log=str(run / "tb"),
        device="cpu",
        **ppo,
    )
    if config.init_from:
        _warm_start(model, config.init_from, layout(config.env_config()))
    return model


def _warm_start(model: PPO, path: str, run_layout: dict[str, float | int]) -> None:
    """Copy the policy weights (log std included) of the model at ``path`` into ``model``."""
    source = PPO.load(path, device="cpu")
    saved = getattr(source, LAYOUT_ATTRIBUTE, None)
    if saved is not None and saved != run_layout:
        raise ConfigError(
            f"init_from: {path!r} was trained on layout {saved}, this run: {run_layout}"
        )
    for name in ("observation_space", "action_space"):
        theirs, ours = getattr(source, name), getattr(model, name)
        same_encoding = name == "observation_space" and saved is not None
        if theirs != ours and not (same_encoding and theirs.shape == ours.shape):
            # with the layout saved and equal, only the declared bounds differ (a presence
            # flag's lower bound, say): the encoded inputs are the same, so the weights fit
            what = "other bounds" if theirs.shape == ours.shape else f"shape {theirs.shape}"
            raise ConfigError(
                f"init_from: {path!r} has an {name} of {what}, this run needs shape {ours.shape}"
            )
    try:
        model.policy.load_state_dict(source.policy.state_dict())
    except RuntimeError as err:
        first = str(err).splitlines()[0]
        raise ConfigError(f"init_from: {path!r} does not fit ppo.net_arch: {first}") from None


def _write_run_files(config: TrainConfig, run: Path, argv: Sequence[str]) -> None:
    atomic_write(run / "config.yaml", yaml.safe_dump(to_dict(config), sort_keys=False))
    env_yaml = yaml.safe_dump(to_dict(config.env_config()), sort_keys=False)
    atomic_write(run / "env_config.yaml", env_yaml)
    command = f"{shlex.join(sys.argv)}\n# main(argv): {shlex.join(argv)}\n# cwd: {os.getcwd()}\n"
    atomic_write(run / "command.txt", command)


def main(argv: Sequence[str] | None = None) -> int:
    """Train (or resume) a shared-parameter PPO policy; returns the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(argv)
    config, run = _resolve(args)
    torch.set_num_threads(config.torch_threads)
    run.mkdir(parents=True, exist_ok=True)
    _write_run_files(config, run, argv)
    env = CorcaVecEnv(config.env_specs(), subprocess=config.subprocess)
    try:
        model = _model(config, env, run, args.resume)
        setattr(model, LAYOUT_ATTRIBUTE, layout(config.env_config()))
        callbacks: list[BaseCallback] = [
            CheckpointCallback(
                max(config.checkpoint_every // env.num_envs, 1), str(run / "checkpoints"), "model"
            )
        ]
        evaluator = None
        if config.eval.every_steps:
            evaluator = DeadlockEvalCallback(
                config.eval,
                config.eval.scenarios or (config.scenario,),
                config.env_overrides(),
                config.scenario_params,
                run / "eval_model.zip",
            )
            callbacks.append(evaluator)
        rich_bar = importlib.util.find_spec("rich") is not None
        if not args.no_progress and not rich_bar:
            callbacks.append(TqdmCallback())
        start_steps = model.num_timesteps
        started = time.perf_counter()
        model.learn(
            max(config.total_timesteps - start_steps, 0),
            callback=callbacks,
            tb_log_name="ppo",
            reset_num_timesteps=not args.resume,
            progress_bar=rich_bar and not args.no_progress,
        )
        wall = time.perf_counter() - started
        save_model(model, run / "model.zip")
        eval_s = evaluator.eval_time_s if evaluator else 0.0
        timing = _timing(config, env, model.num_timesteps - start_steps, wall, eval_s)
    finally:
        env.close()
    atomic_write(run / "timing.json", json.dumps(timing, indent=2))
    print(
        f"trained {timing['agent_steps']} agent-steps in {wall:.1f} s: "
        f"{timing['agent_steps_per_s']:.0f} agent-steps/s, env {100 * timing['env_share']:.1f} % "
        f"of training time (evaluation {eval_s:.1f} s excluded); model: {run / 'model.zip'}"
    )
    if importlib.util.find_spec("matplotlib") is not None:
        plot_learning_curve(run / "tb", run / "learning_curve.png", f"PPO on {config.scenario}")
    return 0


def _timing(
    config: TrainConfig, env: CorcaVecEnv, steps: int, wall_s: float, eval_s: float
) -> dict[str, Any]:
    """Throughput and the env's share of the training time (periodic evaluation excluded)."""
    train_s = max(wall_s - eval_s, 1e-9)
    return {
        "agent_steps": int(steps),
        "wall_time_s": round(wall_s, 3),
        "eval_time_s": round(eval_s, 3),
        "train_time_s": round(train_s, 3),
        "agent_steps_per_s": round(steps / train_s, 1),
        "env_time_s": round(env.env_time_s, 3),
        "env_share": round(env.env_time_s / train_s, 4),
        "slots": env.num_envs,
        "env_copies": env.num_copies,
        "subprocess": config.subprocess,
        "torch_threads": config.torch_threads,
        "cpu_count": os.cpu_count(),
    }
