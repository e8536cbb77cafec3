"""The ``corca`` command: ``eval``, ``render``, ``train`` and ``bench``."""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from collections.abc import Sequence
from dataclasses import replace

from corca_env.config import ConfigError


def _policy_list(text: str) -> tuple[str, ...]:
    return tuple(p for p in text.split(",") if p)


def _eval(args: argparse.Namespace) -> int:
    from corca_env.evaluation import Experiment, PolicySpec, evaluate

    experiment = Experiment.from_yaml(args.experiment) if args.experiment else Experiment()
    changes: dict[str, object] = {}
    if args.policy:
        changes["policies"] = tuple(PolicySpec(name) for name in _policy_list(args.policy))
    for key in ("scenario", "episodes", "seed"):
        if getattr(args, key) is not None:
            changes[key] = getattr(args, key)
    if args.duration_s is not None:
        changes["duration_s"] = args.duration_s
    experiment = replace(experiment, **changes)  # type: ignore[arg-type]
    if args.quick:
        experiment = experiment.quick_version()
    summary = evaluate(
        experiment,
        args.out,
        workers=args.workers,
        logs=args.logs,
        video=not args.no_video,
        plots_on=not args.no_plots,
    )
    print((__import__("pathlib").Path(args.out) / "table.md").read_text(encoding="utf-8"))
    keys = ("simulations", "deadlocks", "collisions", "success_rate", "mean_speed_mps")
    print(json.dumps({p: {k: s[k] for k in keys} for p, s in summary.items()}, indent=1))
    return 0


def _render(args: argparse.Namespace) -> int:
    from corca_env.evaluation import render_episode

    env = {"robot": {"drive": args.drive}} if args.drive else {}
    frames = render_episode(
        args.out, args.scenario, args.policy, seed=args.seed, duration_s=args.duration_s, env=env
    )
    print(f"wrote {args.out}: {frames} frames of {args.policy} on {args.scenario}")
    return 0


def _train(args: argparse.Namespace) -> int:
    import importlib

    try:
        training = importlib.import_module("corca_env.training")
    except ImportError as err:
        raise SystemExit(
            f"corca train needs the train extra: pip install 'corca-env[train]' ({err})"
        ) from None
    return int(training.main(args.train_args) or 0)


def _bench(args: argparse.Namespace) -> int:
    import runpy
    from pathlib import Path

    script = Path(__file__).resolve().parent.parent / "benchmarks" / f"{args.name}.py"
    if not script.exists():
        raise SystemExit(f"no benchmark {args.name!r}: benchmarks live in the source checkout")
    sys.argv = [str(script), *args.bench_args]
    runpy.run_path(str(script), run_name="__main__")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``corca``."""
    parser = argparse.ArgumentParser(prog="corca", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    ev = sub.add_parser("eval", help="score policies on a scenario and write a report folder")
    ev.add_argument("--experiment", help="experiment YAML (configs/experiments/...)")
    ev.add_argument("--policy", help="comma-separated: orca, corca, goal_seek, random, sb3:PATH")
    ev.add_argument("--scenario", help="registered scenario name")
    ev.add_argument("--episodes", type=int)
    ev.add_argument("--seed", type=int)
    ev.add_argument("--duration-s", type=float, dest="duration_s")
    ev.add_argument(
        "--workers", type=int, default=1, help="worker processes (results do not depend on it)"
    )
    ev.add_argument("--out", required=True, help="report folder (an interrupted run resumes)")
    ev.add_argument("--quick", action="store_true", help="the experiment's short version (CI)")
    ev.add_argument("--logs", action="store_true", help="also save full episode logs")
    ev.add_argument("--no-video", action="store_true")
    ev.add_argument("--no-plots", action="store_true")
    ev.set_defaults(func=_eval)

    rd = sub.add_parser("render", help="render one episode to a video file")
    rd.add_argument("--scenario", default="crossing")
    rd.add_argument("--policy", default="orca")
    rd.add_argument("--seed", type=int, default=0)
    rd.add_argument("--duration-s", type=float, dest="duration_s")
    rd.add_argument("--drive", choices=("diff", "omni"))
    rd.add_argument("--out", default="runs/episode.mp4")
    rd.set_defaults(func=_render)

    tr = sub.add_parser(
        "train", help="train a shared-parameter policy (train extra)", add_help=False
    )
    tr.add_argument("train_args", nargs=argparse.REMAINDER)
    tr.set_defaults(func=_train)

    bn = sub.add_parser("bench", help="run a script of benchmarks/")
    bn.add_argument("name", help="env_step, orca, protocol, scaling")
    bn.add_argument("bench_args", nargs=argparse.REMAINDER)
    bn.set_defaults(func=_bench)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``corca`` console script."""
    parser = build_parser()
    args, unknown = parser.parse_known_args(argv)
    if unknown and args.command != "train":
        parser.error(f"unrecognized arguments: {' '.join(unknown)}")
    if args.command == "train":  # every option belongs to corca_env.training's own parser
        args.train_args = [*unknown, *args.train_args]
    try:
        return int(args.func(args))
    except (ConfigError, ValueError) as err:
        print(f"corca {args.command}: error: {err}", file=sys.stderr)
        print(
            f"  command: corca {shlex.join(sys.argv[1:] if argv is None else list(argv))}",
            file=sys.stderr,
        )
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
