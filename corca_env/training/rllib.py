"""``corca train --trainer rllib``: RLlib PPO with one policy shared by every robot (rllib extra).

The env is :class:`~corca_env.envs.corca_env.CorcaParallelEnv` behind RLlib's own PettingZoo
wrapper (``ParallelPettingZooEnv``); every agent maps to the one module ``shared``, so the
parameters are shared as in the SB3 trainer. The same ``configs/train/ppo.yaml`` blocks and
``--set`` overrides apply: ``ppo.*`` maps onto RLlib's PPO settings (a train batch of
``n_steps x robots x n_envs`` agent-steps, ``batch_size`` as the minibatch, ``net_arch`` as the
tanh MLP), ``n_envs`` copies become that many env runners (one process each; one copy samples
in this process) and ``total_timesteps`` counts agent-steps. ``ppo.log_std_init``,
``subprocess``, ``eval.*``, ``checkpoint_every`` and ``init_from`` are SB3-only and unused here.

Run folder: ``config.yaml``, ``env_config.yaml``, ``command.txt``, ``checkpoint/`` (RLlib's
algorithm checkpoint plus ``corca_layout.json``: score it with
``corca eval --policy rllib:RUN/checkpoint``), ``progress.jsonl`` (one line per iteration)
and ``timing.json`` (agent-steps/s).
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import shutil
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml

from corca_env.atomic import atomic_write
from corca_env.config import ConfigError, configs_dir, to_dict
from corca_env.training.config import TrainConfig, load_train_config, parse_set
from corca_env.training.copies import EnvSpec
from corca_env.training.features import layout

ENV_NAME = "corca_env"
"""The name the trainer registers its env creator under in RLlib."""

MODULE_ID = "shared"
"""The one RLModule every robot maps to."""

LAYOUT_FILE = "corca_layout.json"
"""Beside the checkpoint: the observation layout (:func:`layout`) and the model's input size."""

MISSING_RLLIB = (
    "corca train --trainer rllib needs RLlib, which is not installed; install PyTorch, then the "
    "rllib extra: pip install 'corca-env[rllib]'"
)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``corca train --trainer rllib``."""
    parser = argparse.ArgumentParser(prog="corca train --trainer rllib", description=__doc__)
    parser.add_argument("--trainer", choices=("sb3", "rllib"), default="rllib", help="rllib")
    parser.add_argument("--config", default=str(configs_dir() / "train" / "ppo.yaml"))
    parser.add_argument("--scenario", default="random_arena", help="YAML block (and scenario)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="dotted override, value parsed as YAML (ppo.n_steps=128)")  # fmt: skip
    parser.add_argument("--seed", type=int)
    parser.add_argument("--total-timesteps", type=int, dest="total_timesteps")
    parser.add_argument("--n-envs", type=int, dest="n_envs", help="env copies (env runners)")
    parser.add_argument("--torch-threads", type=int, dest="torch_threads")
    parser.add_argument("--out", help="run folder (default runs/train/rllib_<block>_seed<seed>)")
    parser.add_argument("--no-progress", action="store_true", help="no line per iteration")
    return parser


def shared_module(agent_id: Any, *args: Any, **kwargs: Any) -> str:
    """RLlib's policy mapping: every robot acts through :data:`MODULE_ID`."""
    return MODULE_ID


def make_env(env_config: Any) -> Any:
    """RLlib's env creator: copy ``worker_index - 1`` of ``env_config["specs"]``, wrapped.

    Env runner ``w`` (1, 2, ...) builds copy ``w - 1``; sampling in the driver (no runners,
    ``worker_index`` 0) builds copy 0.
    """
    from ray.rllib.env.wrappers.pettingzoo_env import ParallelPettingZooEnv

    specs = env_config["specs"]
    index = max(int(getattr(env_config, "worker_index", 0)) - 1, 0) % len(specs)
    return ParallelPettingZooEnv(EnvSpec(**specs[index]).build())


def ppo_config(config: TrainConfig) -> Any:
    """RLlib's ``PPOConfig`` for ``config``: one shared module over all robots of all copies."""
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig
    from ray.rllib.core.rl_module.multi_rl_module import MultiRLModuleSpec
    from ray.rllib.core.rl_module.rl_module import RLModuleSpec

    specs = config.env_specs()
    robots = 0
    for spec in specs:
        probe = spec.build()
        robots += probe.num_robots
        probe.close()
    ppo = config.ppo
    model = DefaultModelConfig(fcnet_hiddens=list(ppo.net_arch), fcnet_activation="tanh")
    plain = [
        {"scenario": s.scenario, "env": dict(s.env), "scenario_params": dict(s.scenario_params)}
        for s in specs
    ]
    return (
        PPOConfig()
        .environment(ENV_NAME, env_config={"specs": plain})
        .framework("torch")
        .env_runners(num_env_runners=0 if len(specs) == 1 else len(specs))
        .learners(num_learners=0)
        .multi_agent(
            policies={MODULE_ID}, policy_mapping_fn=shared_module, count_steps_by="agent_steps"
        )
        .rl_module(
            rl_module_spec=MultiRLModuleSpec(
                rl_module_specs={MODULE_ID: RLModuleSpec(model_config=model)}
            )
        )
        .training(
            lr=ppo.learning_rate,
            gamma=ppo.gamma,
            lambda_=ppo.gae_lambda,
            clip_param=ppo.clip_range,
            entropy_coeff=ppo.ent_coef,
            vf_loss_coeff=ppo.vf_coef,
            grad_clip=ppo.max_grad_norm,
            grad_clip_by="global_norm",
            num_epochs=ppo.n_epochs,
            minibatch_size=ppo.batch_size,
            train_batch_size_per_learner=ppo.n_steps * robots,
        )
        .debugging(seed=config.seed)
    )


def _resolve(args: argparse.Namespace) -> tuple[TrainConfig, Path]:
    overrides: dict[str, Any] = parse_set(args.set)
    for key in ("seed", "total_timesteps", "n_envs", "torch_threads"):
        if getattr(args, key) is not None:
            overrides[key] = getattr(args, key)
    config = load_train_config(args.config, args.scenario, overrides)
    run = Path(args.out or f"runs/train/rllib_{args.scenario}_seed{config.seed}")
    if (run / "config.yaml").exists():
        raise ConfigError(f"{run} already holds a run: pass another --out")
    return config, run


def _import_rllib() -> Any:
    try:
        import ray
        from ray.rllib.env.wrappers.pettingzoo_env import ParallelPettingZooEnv  # noqa: F401
        from ray.tune.registry import register_env
    except ImportError:
        raise ConfigError(MISSING_RLLIB) from None
    register_env(ENV_NAME, make_env)
    return ray


def _agent_steps(result: dict[str, Any]) -> int:
    lifetime = result["env_runners"].get("num_module_steps_sampled_lifetime", {})
    return int(lifetime.get(MODULE_ID, 0))


def save_checkpoint(algo: Any, config: TrainConfig, target: Path) -> None:
    """Save ``algo`` to ``target`` with the layout file, replacing an older checkpoint whole."""
    temp = target.with_name(f".{target.name}.tmp")
    shutil.rmtree(temp, ignore_errors=True)
    algo.save_to_path(str(temp.resolve()))
    module = algo.get_module(MODULE_ID)
    size = int(module.observation_space.shape[0])
    facts = {"layout": layout(config.env_config()), "input_size": size, "module": MODULE_ID}
    atomic_write(temp / LAYOUT_FILE, json.dumps(facts, indent=2))
    shutil.rmtree(target, ignore_errors=True)
    os.replace(temp, target)


def main(argv: Sequence[str] | None = None) -> int:
    """Train a shared-parameter RLlib PPO policy; returns the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(argv)
    ray = _import_rllib()
    config, run = _resolve(args)
    import torch

    torch.set_num_threads(config.torch_threads)
    run.mkdir(parents=True, exist_ok=True)
    atomic_write(run / "config.yaml", yaml.safe_dump(to_dict(config), sort_keys=False))
    env_yaml = yaml.safe_dump(to_dict(config.env_config()), sort_keys=False)
    atomic_write(run / "env_config.yaml", env_yaml)
    command = f"{shlex.join(sys.argv)}\n# main(argv): {shlex.join(argv)}\n# cwd: {os.getcwd()}\n"
    atomic_write(run / "command.txt", command)
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    os.environ.setdefault("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")  # a loopback-only Ray
    # One CPU per env runner at least (each reserves one), as SB3's subprocess copies would take.
    cpus = max(os.cpu_count() or 1, config.n_envs)
    ray.init(address="local", num_cpus=cpus, include_dashboard=False, logging_level="ERROR")
    try:
        algo = ppo_config(config).build_algo()
        steps, lines = 0, []
        started = time.perf_counter()
        while steps < config.total_timesteps:
            result = algo.train()
            steps = _agent_steps(result)
            line = {
                "iteration": int(result["training_iteration"]),
                "agent_steps": steps,
                "time_s": round(time.perf_counter() - started, 3),
                "episode_return_mean": result["env_runners"].get("episode_return_mean"),
            }
            lines.append(json.dumps(line))
            if not args.no_progress:
                print(json.dumps(line), flush=True)
        wall = time.perf_counter() - started
        save_checkpoint(algo, config, run / "checkpoint")
        algo.stop()
    finally:
        ray.shutdown()
    atomic_write(run / "progress.jsonl", "\n".join(lines) + "\n")
    timing = {
        "trainer": "rllib",
        "agent_steps": steps,
        "wall_time_s": round(wall, 3),
        "agent_steps_per_s": round(steps / max(wall, 1e-9), 1),
        "env_copies": config.n_envs,
        "torch_threads": config.torch_threads,
        "cpu_count": os.cpu_count(),
    }
    atomic_write(run / "timing.json", json.dumps(timing, indent=2))
    print(
        f"trained {steps} agent-steps in {wall:.1f} s: {timing['agent_steps_per_s']:.0f} "
        f"agent-steps/s (RLlib PPO, {config.n_envs} env copies); checkpoint: "
        f"{run / 'checkpoint'} (corca eval --policy rllib:{run / 'checkpoint'})"
    )
    return 0
