"""Running an experiment: seeded episodes in worker processes or Ray tasks, resumable, then reports.

Output folder layout: ``config.yaml`` (the resolved experiment), ``episodes/<policy>/<k>.json``
(one per finished episode; a resumed run skips these), ``environment.json`` (the software that
computed them, :mod:`~corca_env.evaluation.provenance`), ``episodes.jsonl``, ``summary.json``,
``summary.csv``, ``table.md``, ``speed_histogram.png``, ``halts.png``, ``trajectories.png`` and
``episode.mp4``. Every file is written atomically. While a run is going, ``.corca-eval.lock``
holds its process id, so that a second run into the same folder refuses instead of redoing it.
"""

from __future__ import annotations

import contextlib
import json
import math
import multiprocessing
import os
import signal
import sys
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from tqdm import tqdm

from corca_env.atomic import atomic_write
from corca_env.config import ConfigError, EnvConfig, to_dict, unknown_choice_error
from corca_env.envs.factory import resolve_config
from corca_env.evaluation import plots
from corca_env.evaluation.experiment import Experiment
from corca_env.evaluation.provenance import environment_info
from corca_env.evaluation.ray_backend import import_ray, ray_session, run_tasks
from corca_env.evaluation.report import (
    NOT_COMPARABLE,
    aggregate,
    paper_comparable,
    summary_csv,
    symmetric_notice,
    table_markdown,
)
from corca_env.evaluation.rollout import EpisodeTask, run_episode
from corca_env.evaluation.video import render_episode
from corca_env.policies.team import make_team
from corca_env.scenarios import build_scenario

TRAJECTORY_STRIDE = 5

LOCK_NAME = ".corca-eval.lock"
"""The run lock of an output folder: it holds the process id of the run writing there."""


def _notice(message: str) -> None:
    print(f"corca: {message}", file=sys.stderr, flush=True)


def _pid_alive(pid: int) -> bool:
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # it exists, owned by someone else
    return True


@contextlib.contextmanager
def run_lock(out: Path) -> Iterator[Path]:
    """Hold ``out``'s run lock for the ``with`` block; a lock left by a dead process is taken.

    Raises:
        ConfigError: If a live process holds the lock (naming the lock file and its PID).
    """
    out.mkdir(parents=True, exist_ok=True)
    lock = out / LOCK_NAME
    for _ in range(2):
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            text = lock.read_text(encoding="utf-8").strip() if lock.exists() else ""
            pid = int(text) if text.isdigit() else 0
            if _pid_alive(pid):
                raise ConfigError(
                    f"{out} is in use by another corca eval (PID {pid}, lock file {lock}): wait "
                    "for it to finish or use another --out"
                ) from None
            with contextlib.suppress(FileNotFoundError):
                lock.unlink()  # stale: its process is gone
            continue
        with os.fdopen(fd, "w", encoding="utf-8") as stream:
            stream.write(f"{os.getpid()}\n")
        break
    else:
        raise ConfigError(f"could not take the run lock {lock}: delete it if no eval is running")
    try:
        yield lock
    finally:
        with contextlib.suppress(FileNotFoundError):
            lock.unlink()


def load_episode(path: Path) -> dict[str, Any]:
    """Read one finished episode's file, naming the file and the fix when it is corrupt."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (ValueError, UnicodeDecodeError) as err:
        raise ConfigError(
            f"corrupt episode file {path} ({err}); delete it to re-run that episode"
        ) from None
    if not isinstance(data, dict) or "policy" not in data or "episode" not in data:
        raise ConfigError(f"corrupt episode file {path}; delete it to re-run that episode")
    return data


def _json_safe(value: Any) -> Any:
    """NaN and infinities become ``null`` so that the JSON files are standard."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json_safe(v) for v in value]
    return value


def _episode_path(out: Path, task: EpisodeTask) -> Path:
    return out / "episodes" / task.label / f"{task.index:05d}.json"


def _tasks(experiment: Experiment, out: Path, logs: bool) -> list[EpisodeTask]:
    env = dict(experiment.env)
    if experiment.duration_s is not None:
        env["duration_s"] = experiment.duration_s
    tasks = []
    for spec in experiment.policies:
        for k in range(experiment.episodes):
            log = out / "logs" / spec.title / f"{k:05d}.jsonl.gz" if logs else None
            tasks.append(
                EpisodeTask(
                    scenario=experiment.scenario,
                    policy=spec.name,
                    policy_params=dict(spec.params),
                    label=spec.title,
                    index=k,
                    seed=experiment.seed + k,
                    env=env,
                    scenario_params=dict(experiment.scenario_params),
                    log_path=str(log) if log else None,
                    trajectory_stride=TRAJECTORY_STRIDE if k == 0 else 0,
                )
            )
    return tasks


def _without_policies(resolved: dict[str, Any]) -> dict[str, Any]:
    return {**resolved, "experiment": {**resolved["experiment"], "policies": None}}


def _check_resume(out: Path, resolved: dict[str, Any]) -> None:
    """Refuse to mix episodes of a different experiment into an existing folder.

    The same protocol may gain policies: finished episodes of a policy whose label, name and
    parameters are unchanged are kept, so adding C-ORCA to a finished ORCA run reuses ORCA's.
    """
    saved = out / "config.yaml"
    if saved.exists():
        try:
            previous = yaml.safe_load(saved.read_text(encoding="utf-8"))
            _ = previous["experiment"]["policies"]  # the keys that resuming compares
        except (yaml.YAMLError, UnicodeDecodeError, TypeError, KeyError):
            raise ConfigError(
                f"corrupt {saved}: it cannot tell which experiment the folder holds; use a new "
                "--out folder"
            ) from None
        before = {p["label"] or p["name"]: p for p in previous["experiment"]["policies"]}
        now = {p["label"] or p["name"]: p for p in resolved["experiment"]["policies"]}
        clash = [t for t in before.keys() & now.keys() if before[t] != now[t]]
        if _without_policies(previous) != _without_policies(resolved) or clash:
            raise ConfigError(
                f"{out} holds a different experiment (config.yaml differs"
                f"{': policy ' + ', '.join(clash) if clash else ''}): use a new --out folder"
            )
    atomic_write(saved, yaml.safe_dump(resolved, sort_keys=False))


ENVIRONMENT_NAME = "environment.json"
"""Where a report folder lists the software environments that computed its episodes."""


def _record_environment(out: Path) -> None:
    """Add this process's software environment to the folder's list, if it is a new one.

    A resumed run on other library versions or another commit says so: its episodes may differ
    in the last bits from the earlier ones (:mod:`~corca_env.evaluation.provenance`).
    """
    path = out / ENVIRONMENT_NAME
    runs: list[dict[str, Any]] = []
    if path.exists():
        try:
            runs = list(json.loads(path.read_text(encoding="utf-8"))["runs"])
        except (json.JSONDecodeError, UnicodeDecodeError, TypeError, KeyError):
            raise ConfigError(
                f"corrupt {path}: it should hold {{'runs': [...]}}; remove it or use a new --out "
                "folder"
            ) from None
    now = environment_info()
    if runs and runs[-1] == now:
        return
    if runs:
        _notice(
            f"{out} holds episodes computed with other software ({ENVIRONMENT_NAME} lists "
            "both): results can differ between library versions or commits"
        )
    runs.append(now)
    atomic_write(path, json.dumps({"runs": runs}, indent=2))


BACKENDS = ("process", "ray")
"""Where episodes run: ``process`` (this machine's worker processes) or ``ray`` (Ray tasks)."""


@contextlib.contextmanager
def _results(
    tasks: list[EpisodeTask], workers: int | None, backend: str, address: str | None
) -> Iterator[Iterator[dict[str, Any]]]:
    """The episode results of ``backend``, in the order they finish, for the ``with`` block."""
    if backend == "ray":
        with (
            ray_session(address, workers) as count,
            contextlib.closing(run_tasks(tasks, count)) as results,
        ):
            yield results
    elif workers is None or workers <= 1:
        yield map(run_episode, tasks)
    else:
        context = multiprocessing.get_context("spawn")
        with context.Pool(workers, initializer=_ignore_sigint) as pool:
            yield pool.imap_unordered(run_episode, tasks)


def _run(
    tasks: list[EpisodeTask], out: Path, workers: int | None, backend: str, address: str | None
) -> None:
    if not tasks:
        return
    with _results(tasks, workers, backend, address) as results:
        bar = tqdm(total=len(tasks), desc="episodes", unit="ep", dynamic_ncols=True)
        try:
            _drain(results, tasks, out, bar)
        finally:
            bar.close()


def _ignore_sigint() -> None:
    """Workers leave Ctrl-C to the parent, which stops them and keeps the finished episodes."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _drain(
    results: Iterator[dict[str, Any]], tasks: list[EpisodeTask], out: Path, bar: tqdm
) -> None:
    by_key = {(t.label, t.index): t for t in tasks}
    for result in results:
        task = by_key[(result["policy"], result["episode"])]
        atomic_write(_episode_path(out, task), json.dumps(_json_safe(result), allow_nan=False))
        bar.update(1)


def evaluate(
    experiment: Experiment,
    out_dir: str | Path,
    workers: int | None = 1,
    logs: bool = False,
    video: bool = True,
    plots_on: bool = True,
    backend: str = "process",
    address: str | None = None,
) -> dict[str, dict[str, Any]]:
    """Run (or resume) every episode of ``experiment`` and write the report files.

    Episode ``k`` of every policy uses seed ``experiment.seed + k``, so results do not depend on
    ``workers``, on the backend or on interruptions.

    Args:
        experiment: The protocol.
        out_dir: The report folder (an interrupted run resumes there).
        workers: Episodes run at once. ``process``: worker processes (``None`` or 1: in this
            process); ``ray``: Ray tasks in flight (``None``: the CPUs in Ray's resources).
        logs: Also save full per-step episode logs.
        video: Render the example video.
        plots_on: Write the PNG figures.
        backend: One of :data:`BACKENDS`.
        address: The Ray cluster to run on (``ray`` only; ``None``: a local Ray).

    Returns:
        The per-policy aggregates written to ``summary.json`` (undefined values ``None``, so that
        the result prints as standard JSON).
    """
    out = Path(out_dir)
    if backend not in BACKENDS:
        raise unknown_choice_error("backend", backend, list(BACKENDS))
    if address is not None and backend != "ray":
        raise ConfigError(f"an address ({address}) is for --backend ray; add --backend ray")
    if backend == "ray":
        import_ray()  # a missing extra fails before any episode or lock
    for spec in experiment.policies:
        make_team(spec.name, **spec.params)  # a bad name or parameter fails before any worker
    env_config = resolve_config(experiment.scenario, experiment.scenario_params, **experiment.env)
    resolved = {"experiment": to_dict(experiment), "env": to_dict(env_config)}
    with run_lock(out):
        _check_resume(out, _json_safe(resolved))
        tasks = _tasks(experiment, out, logs)
        done = [t for t in tasks if _episode_path(out, t).exists()]
        for task in done:  # a corrupt file fails now, not after the missing episodes have run
            load_episode(_episode_path(out, task))
        missing = [t for t in tasks if t not in done]
        if missing:
            _record_environment(out)
        _run(missing, out, workers, backend, address)
        return _report(experiment, out, env_config, tasks, video, plots_on)


SWEEP_METRICS = ("success_rate", "deadlocks", "collisions", "mean_speed_mps")
"""Summary aggregates that a sweep tabulates and plots against the swept value."""


def _slug(point: Mapping[str, Any]) -> str:
    return ",".join(f"{key}={value}" for key, value in point.items()).replace("/", "_")


def evaluate_sweep(
    experiment: Experiment,
    out_dir: str | Path,
    workers: int = 1,
    logs: bool = False,
    plots_on: bool = True,
) -> list[dict[str, Any]]:
    """Run (or resume) every point of ``experiment.sweep`` and write the sweep report.

    Point ``p`` is a whole experiment (:meth:`Experiment.points`) run by :func:`evaluate` in
    ``points/<path=value,...>/``, so an interrupted sweep resumes where it stopped, episode by
    episode. Then ``sweep.md`` and ``sweep.json`` (one row per point and policy: the swept
    values and :data:`SWEEP_METRICS`) and, with plots on, ``plots/sweep_<metric>.png`` (the
    metric against the first swept value, one line per policy and per value of the others).
    No videos are made for the points.

    Returns:
        The rows of ``sweep.json``.
    """
    out = Path(out_dir)
    points = experiment.points()  # every point validated before any run
    rows: list[dict[str, Any]] = []
    for point, single in points:
        summary = evaluate(
            single, out / "points" / _slug(point), workers, logs, video=False, plots_on=False
        )
        for policy, agg in summary.items():
            rows.append({**point, "policy": policy, **{m: agg.get(m) for m in SWEEP_METRICS}})
    keys = list(experiment.sweep)
    head = [*keys, "policy", *SWEEP_METRICS]
    lines = [f"# {experiment.name}: {experiment.scenario}, sweep of {', '.join(keys)}", ""]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in rows:
        cells = [f"{v:.3f}" if isinstance(v, float) else str(v) for v in (row[h] for h in head)]
        lines.append("| " + " | ".join(cells) + " |")
    atomic_write(out / "sweep.md", "\n".join(lines) + "\n")
    atomic_write(out / "sweep.json", json.dumps(_json_safe(rows), indent=1) + "\n")
    if plots_on:
        for metric in SWEEP_METRICS:
            png = plots.sweep_png(rows, keys, metric)
            atomic_write(out / "plots" / f"sweep_{metric}.png", png)
    return rows


def is_paper_protocol(experiment: Experiment) -> bool:
    """Whether ``experiment`` is the paper's Table 1 set-up: roaming, nothing overridden.

    Only then do reports show the paper's values beside ours (not comparable when shorter).
    """
    return (
        experiment.scenario == "roaming" and not experiment.env and not experiment.scenario_params
    )


def _report(
    experiment: Experiment,
    out: Path,
    env_config: EnvConfig,
    tasks: list[EpisodeTask],
    video: bool,
    plots_on: bool,
) -> dict[str, dict[str, Any]]:
    episodes = [load_episode(_episode_path(out, t)) for t in tasks]
    summary: dict[str, dict[str, Any]] = {}
    for spec in experiment.policies:
        mine = [e for e in episodes if e["policy"] == spec.title]
        summary[spec.title] = aggregate([_nan(e) for e in mine])
    lines = [
        json.dumps({k: v for k, v in e.items() if k != "trajectory"}, allow_nan=False)
        for e in episodes
    ]
    atomic_write(out / "episodes.jsonl", "\n".join(lines) + "\n")
    safe = _json_safe(summary)
    atomic_write(out / "summary.json", json.dumps(safe, indent=2, allow_nan=False))
    atomic_write(out / "summary.csv", summary_csv(summary))
    title = f"{experiment.name}: {experiment.scenario}"
    paper = is_paper_protocol(experiment)
    atomic_write(out / "table.md", table_markdown(summary, title, paper=paper))
    if symmetric_notice(summary):
        _notice(symmetric_notice(summary))
    if paper and not all(paper_comparable(agg) for agg in summary.values()):
        _notice(f"{NOT_COMPARABLE} (table.md says so too)")
    if plots_on:
        _notice(f"writing the plots to {out} (speed histogram, halts, trajectories)")
        _write_plots(out, experiment, env_config, summary, episodes)
    if video and experiment.video_s > 0:
        first = experiment.policies[0]
        duration = min(experiment.video_s, experiment.duration_s or experiment.video_s)
        _notice(
            f"rendering the example video {out / 'episode.mp4'} ({duration:g} s of "
            f"{first.title}, episode 0)"
        )
        render_episode(
            out / "episode.mp4",
            experiment.scenario,
            first.name,
            seed=experiment.seed,
            duration_s=duration,
            policy_params=first.params,
            env=experiment.env,
            scenario_params=experiment.scenario_params,
        )
    return safe


def _nan(episode: dict[str, Any]) -> dict[str, Any]:
    """Undo :func:`_json_safe` for aggregation: ``null`` scalars are NaN again."""
    return {k: (math.nan if v is None else v) for k, v in episode.items()}


def _write_plots(
    out: Path,
    experiment: Experiment,
    config: EnvConfig,
    summary: dict[str, dict[str, Any]],
    episodes: list[dict[str, Any]],
) -> None:
    bin_mps = config.monitor.speed_bin_mps
    atomic_write(out / "speed_histogram.png", plots.speed_histogram_png(summary, bin_mps))
    atomic_write(out / "halts.png", plots.halt_counts_png(summary))
    example = next(e for e in episodes if e["episode"] == 0)
    spec = build_scenario(config.scenario, config.robot.radius_m, np.random.default_rng(0))
    title = f"{example['policy']} on {experiment.scenario}, episode 0"
    atomic_write(
        out / "trajectories.png", plots.trajectories_png(example["trajectory"], spec.walls, title)
    )
