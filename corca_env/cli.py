"""The ``corca`` command: ``eval``, ``render``, ``train`` and ``bench``.

Errors a user can fix (a wrong name, a missing file, a folder another run holds) end in one line
``corca <command>: error: <cause>; <fix>`` and exit status 2; Ctrl-C exits with 130.
"""

from __future__ import annotations

import argparse
import difflib
import json
import sys
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

import yaml

from corca_env import kernel_cache
from corca_env.config import ConfigError, configs_dir, unknown_choice_error

if TYPE_CHECKING:
    from corca_env.evaluation import Experiment

BENCHMARKS = Path(__file__).resolve().parent.parent / "benchmarks"
"""The benchmark scripts of a source checkout (``corca bench NAME`` runs ``NAME.py``)."""


def package_version() -> str:
    """The installed distribution's version, or the package's own when run from a checkout."""
    from importlib import metadata

    try:
        return metadata.version("corca-env")
    except metadata.PackageNotFoundError:
        from corca_env import __version__

        return __version__


class _HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Show ``(default: X)`` only where there is a default worth showing (not None or off)."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if action.default in (None, False, argparse.SUPPRESS) or action.nargs == "...":
            return text
        return super()._get_help_string(action) or text


def _notice(message: str) -> None:
    print(f"corca: {message}", file=sys.stderr, flush=True)


def kernels_cached(root: Path = kernel_cache.PACKAGE) -> bool:
    """Whether numba has cached compiled kernels for this source (else the first run compiles).

    Looks for numba's index files (``*.nbi``) in the package's keyed cache folder
    (:func:`corca_env.kernel_cache.directory`).
    """
    return any(kernel_cache.directory(root).rglob("*.nbi"))


def _compile_notice() -> None:
    if not kernels_cached():
        _notice(
            "compiling the numba kernels on first use (about a minute, once: they are cached on "
            "disk for every later run)"
        )


def _policy_list(text: str) -> tuple[str, ...]:
    return tuple(p for p in text.split(",") if p)


def _experiment_examples() -> str:
    files = sorted((configs_dir() / "experiments").glob("*.yaml"))
    return ", ".join(f"configs/experiments/{p.name}" for p in files) or "none shipped"


def load_experiment(path: str) -> Experiment:
    """Load ``--experiment``, turning a missing file, a folder or broken YAML into one line."""
    from corca_env.evaluation import Experiment

    file = Path(path)
    if not file.exists():
        raise ConfigError(
            f"--experiment {path}: no such file; pass an experiment YAML such as "
            f"{_experiment_examples()}"
        )
    if file.is_dir():
        inside = sorted(p.name for p in file.iterdir() if p.suffix in (".yaml", ".yml"))
        listed = f" (YAML files in it: {', '.join(inside)})" if inside else ""
        raise ConfigError(f"--experiment {path} is a folder; pass one YAML file{listed}")
    try:
        return Experiment.from_yaml(file)
    except (yaml.YAMLError, UnicodeDecodeError) as err:
        mark = getattr(err, "problem_mark", None)
        where = f" (line {mark.line + 1})" if mark is not None else ""
        raise ConfigError(
            f"--experiment {path} is not a YAML file{where}; pass an experiment YAML such as "
            f"{_experiment_examples()}"
        ) from None


def _finished_episodes(out: Path) -> int:
    return sum(1 for _ in (out / "episodes").glob("*/*.json"))


def _eval(args: argparse.Namespace) -> int:
    from corca_env.evaluation import PolicySpec, evaluate
    from corca_env.scenarios import scenario_names

    if not args.experiment and not args.scenario:
        raise ConfigError(
            "say what to evaluate: --scenario NAME (one of "
            f"{', '.join(scenario_names())}) or --experiment FILE (the paper's protocol: "
            "configs/experiments/paper_table1.yaml)"
        )
    from corca_env.evaluation import Experiment

    experiment = load_experiment(args.experiment) if args.experiment else Experiment()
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
    _compile_notice()
    if experiment.sweep:
        from corca_env.evaluation.runner import evaluate_sweep

        evaluate_sweep(
            experiment, args.out, workers=args.workers, logs=args.logs,
            plots_on=not args.no_plots,
        )  # fmt: skip
        print((Path(args.out) / "sweep.md").read_text(encoding="utf-8"))
        return 0
    summary = evaluate(
        experiment,
        args.out,
        workers=args.workers,
        logs=args.logs,
        video=not args.no_video,
        plots_on=not args.no_plots,
        backend=args.backend,
        address=args.address,
    )
    print((Path(args.out) / "table.md").read_text(encoding="utf-8"))
    keys = ("simulations", "deadlocks", "collisions", "success_rate", "mean_speed_mps")
    print(json.dumps({p: {k: s[k] for k in keys} for p, s in summary.items()}, indent=1))
    return 0


def _render(args: argparse.Namespace) -> int:
    from corca_env.evaluation import render_episode

    env = {"robot": {"drive": args.drive}} if args.drive else {}
    _compile_notice()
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
        raise ConfigError(
            f"corca train needs the train extra ({err}); install PyTorch, then "
            "pip install 'corca-env[train]'"
        ) from None
    return int(training.main(args.train_args) or 0)


def benchmark_names() -> list[str]:
    """The scripts ``corca bench`` can run (empty outside a source checkout)."""
    return sorted(p.stem for p in BENCHMARKS.glob("*.py")) if BENCHMARKS.is_dir() else []


def _bench(args: argparse.Namespace) -> int:
    import runpy

    names = benchmark_names()
    if not names:
        raise ConfigError("no benchmarks/ folder here; benchmarks live in the source checkout")
    if args.name is None:
        raise ConfigError(f"name a benchmark: {', '.join(names)}")
    if args.name not in names:
        raise unknown_choice_error("benchmark", args.name, names)
    script = BENCHMARKS / f"{args.name}.py"
    sys.argv = [str(script), *args.bench_args]
    runpy.run_path(str(script), run_name="__main__")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``corca``."""
    parser = argparse.ArgumentParser(
        prog="corca", description=__doc__.split("\n", 1)[0], formatter_class=_HelpFormatter
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {package_version()}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    ev = sub.add_parser(
        "eval",
        help="score policies on a scenario and write a report folder",
        description="Score policies on the same seeded episodes and write a report folder "
        "(table.md, summary.json/csv, plots, a video). Choose --scenario or --experiment; the "
        "other flags override the experiment's values.",
        formatter_class=_HelpFormatter,
    )
    ev.add_argument(
        "--experiment", metavar="FILE", help="experiment YAML, e.g. configs/experiments/..."
    )
    ev.add_argument(
        "--scenario",
        metavar="NAME",
        help="registered scenario (antipodal, crossing, roaming, ...; a wrong name lists them)",
    )
    ev.add_argument(
        "--policy",
        metavar="LIST",
        help="comma-separated: orca, corca, goal_seek, random, sb3:PATH "
        "(default: the experiment's, orca with --scenario)",
    )
    ev.add_argument(
        "--episodes",
        type=int,
        metavar="N",
        help="episodes per policy (default: the experiment's, 10 with --scenario)",
    )
    ev.add_argument(
        "--seed",
        type=int,
        metavar="S",
        help="episode k uses seed S + k (default: the experiment's, 0 with --scenario)",
    )
    ev.add_argument(
        "--duration-s",
        type=float,
        dest="duration_s",
        metavar="T",
        help="simulated seconds per episode (default: the experiment's or the scenario's)",
    )
    ev.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="episodes at once (default: 1 process; with --backend ray, the CPUs Ray reports); "
        "the results do not depend on it",
    )
    ev.add_argument(
        "--backend",
        choices=("process", "ray"),
        default="process",
        help="run the episodes in worker processes here, or as Ray tasks (the ray extra)",
    )
    ev.add_argument(
        "--address",
        metavar="ADDR",
        help="with --backend ray: the cluster (HOST:PORT, ray://HOST:PORT or auto; default: a "
        "local Ray for this run)",
    )
    ev.add_argument(
        "--out",
        required=True,
        metavar="DIR",
        help="report folder; an interrupted run resumes there, one run at a time",
    )
    ev.add_argument(
        "--quick", action="store_true", help="the experiment's short version (CI, smoke checks)"
    )
    ev.add_argument(
        "--logs", action="store_true", help="also save full per-step episode logs (large)"
    )
    ev.add_argument("--no-video", action="store_true", help="skip the example video")
    ev.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    ev.set_defaults(func=_eval, parser=ev)

    rd = sub.add_parser(
        "render",
        help="render one episode to a video file",
        description="Render one episode of one policy to a video (the render extra).",
        formatter_class=_HelpFormatter,
    )
    rd.add_argument("--scenario", default="crossing", metavar="NAME", help="registered scenario")
    rd.add_argument("--policy", default="orca", help="orca, corca, goal_seek, random or sb3:PATH")
    rd.add_argument("--seed", type=int, default=0, help="the episode's seed")
    rd.add_argument(
        "--duration-s",
        type=float,
        dest="duration_s",
        metavar="T",
        help="simulated seconds (default: the scenario's)",
    )
    rd.add_argument(
        "--drive", choices=("diff", "omni"), help="drive model (default: the scenario's, diff)"
    )
    rd.add_argument("--out", default="runs/episode.mp4", metavar="FILE", help="video file")
    rd.set_defaults(func=_render, parser=rd)

    tr = sub.add_parser(
        "train",
        help="train a shared-parameter policy (train extra; --trainer rllib: the rllib extra; "
        "corca train --help lists its flags)",
        add_help=False,
    )
    tr.add_argument("train_args", nargs=argparse.REMAINDER, help="passed to the trainer")
    tr.set_defaults(func=_train, parser=tr)

    names = benchmark_names()
    bn = sub.add_parser(
        "bench",
        help="run a script of benchmarks/ (source checkout)",
        description="Run one benchmark script of the source checkout's benchmarks/ folder.",
        formatter_class=_HelpFormatter,
    )
    bn.add_argument(
        "name",
        nargs="?",
        metavar="NAME",
        help=f"one of: {', '.join(names) or 'none (no benchmarks/ folder here)'}",
    )
    bn.add_argument("bench_args", nargs=argparse.REMAINDER, help="passed to the script")
    bn.set_defaults(func=_bench, parser=bn)
    return parser


def flag_hint(flag: str, parser: argparse.ArgumentParser) -> str:
    """A did-you-mean hint for a misspelt ``--flag`` (empty when nothing is close)."""
    options = [o for action in parser._actions for o in action.option_strings]
    close = difflib.get_close_matches(flag.split("=", 1)[0], options, n=1, cutoff=0.6)
    return f" (did you mean {close[0]}?)" if close else ""


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``corca`` console script."""
    parser = build_parser()
    args, unknown = parser.parse_known_args(argv)
    if args.command == "train":  # every option belongs to corca_env.training's own parser
        args.train_args = [*unknown, *args.train_args]
    elif unknown:
        flags = [u for u in unknown if u.startswith("-")]
        hints = "".join(flag_hint(f, args.parser) for f in flags[:1])
        args.parser.error(f"unrecognized arguments: {' '.join(unknown)}{hints}")
    try:
        return int(args.func(args))
    except KeyboardInterrupt:
        if args.command == "eval":
            out = Path(args.out)
            print(
                f"\ncorca eval: interrupted; the {_finished_episodes(out)} finished episodes in "
                f"{out} are kept, and running the same command again resumes from them",
                file=sys.stderr,
            )
        else:
            print(f"\ncorca {args.command}: interrupted", file=sys.stderr)
        return 130
    except (ConfigError, ValueError) as err:
        print(f"corca {args.command}: error: {err}", file=sys.stderr)
        return 2
    except OSError as err:
        where = f": {err.filename}" if err.filename else ""
        print(f"corca {args.command}: error: {err.strerror or err}{where}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
