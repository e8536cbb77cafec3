"""The paper's full protocol (roaming, 8 robots, 120 x 3600 s, ORCA and C-ORCA) against the clock.

Runs every episode through the evaluation API with ``--workers`` processes, then profiles one
short episode per policy in this process to split the cost of a step into physics, the
sensors' neighbour search, sonar, perception, observation encoding, metrics, the rest of the
env (its bookkeeping) and the policy. Each phase is the fastest of ``--profile-repeats``
profiled episodes; the timers' own cost, measured on a no-op, is taken off the env step and
printed. Prints the wall time, simulated seconds per wall second and the breakdown.
``--fraction 0.01`` runs 1 % of the episode time (quick check); ``--policies orca`` restricts
the set; ``--backend ray`` runs the episodes as Ray tasks (the ray extra; its wall time
includes Ray's start-up).
``--perception exact,sonar`` runs the protocol once per perception model, back to back in this
process, and prints each one's wall time over the first's; with ``--interleave`` the models'
episodes run interleaved in one pool instead, and their summed episode times are compared
(no breakdown): the fair ratio on a machine whose speed swings for minutes at a time.
"""

from __future__ import annotations

import argparse
import functools
import multiprocessing
import tempfile
import time
from collections import defaultdict
from collections.abc import Callable
from dataclasses import replace
from typing import Any

import corca_env
from corca_env.evaluation import Experiment, PolicySpec, evaluate
from corca_env.evaluation.rollout import EpisodeTask, run_episode
from corca_env.policies.team import make_team, policy_seeds
from corca_env.sensors import base as sensor_base
from corca_env.sim import episode as episode_module

INNER_PHASES = (
    "physics", "neighbour search", "sonar", "perception", "estimate scoring", "metrics",
    "observation",
)  # fmt: skip
"""The phases timed inside the env step; what is left of the step is its bookkeeping.

The neighbour search is the sensor suite's candidate lists, which sonar and perception share
(:func:`~corca_env.sensors.grid.near_pairs`)."""


def _timed(name: str, totals: dict[str, float], fn: Callable[..., Any]) -> Callable[..., Any]:
    """``fn``, adding its time to ``totals[name]`` and counting calls in ``totals[name + "#"]``."""
    calls = name + "#"

    def wrapper(*args: Any, **kwargs: Any) -> Any:
        start = time.perf_counter()
        try:
            return fn(*args, **kwargs)
        finally:
            totals[name] += time.perf_counter() - start
            totals[calls] += 1

    return wrapper


@functools.cache
def timer_cost_s(calls: int = 200_000) -> float:
    """Seconds one :func:`_timed` wrapper adds to a call (a no-op timed against itself).

    The env step is timed around its timed phases, so each wrapped call inside it adds this
    to the step; :func:`breakdown` takes it off the bookkeeping rather than charge the env
    for the profiler. Measured once per process.
    """
    totals: dict[str, float] = defaultdict(float)

    def noop(value: int) -> None:
        return None

    wrapped = _timed("noop", totals, noop)
    best = []
    for fn in (noop, wrapped) * 3:
        start = time.perf_counter()
        for k in range(calls):
            fn(k)
        best.append(time.perf_counter() - start)
    return max(0.0, (min(best[1::2]) - min(best[0::2])) / calls)


def _run(env: Any, policy: str, seed: int) -> None:
    """One whole episode of ``policy`` on ``env`` (untimed)."""
    env.reset(seed=seed)
    team = make_team(policy)
    team.reset(dict(zip(env.agents, policy_seeds(seed, len(env.agents)), strict=True)))
    while env.agents:
        env.step_array(team.act_batch(env.observation_batch()))


def breakdown(
    policy: str, duration_s: float, perception: str = "exact", seed: int = 0
) -> dict[str, float]:
    """Microseconds per control step spent in each phase of one profiled roaming episode.

    A short untimed episode first loads the compiled kernels (a fresh process reads them from
    numba's cache on first call, which would otherwise count as step time). With an estimated
    ``perception`` model, "perception" is the estimator and "estimate scoring" the metrics'
    comparison of its output with the truth.
    """
    totals: dict[str, float] = defaultdict(float)
    model = {"model": perception}
    _run(corca_env.parallel_env("roaming", duration_s=10.0, perception=model), policy, seed)
    env = corca_env.parallel_env("roaming", duration_s=duration_s, perception=model)
    env.reset(seed=seed)
    core = env.core
    if core.quality is not None:
        core.quality.update = _timed("estimate scoring", totals, core.quality.update)  # type: ignore[method-assign]
    core.world.step = _timed("physics", totals, core.world.step)  # type: ignore[method-assign]
    sonar, neighbors = core.sensors.sensors
    sonar.measure = _timed("sonar", totals, sonar.measure)  # type: ignore[method-assign]
    neighbors.measure = _timed("perception", totals, neighbors.measure)  # type: ignore[method-assign]
    core.metrics.update = _timed("metrics", totals, core.metrics.update)  # type: ignore[method-assign]
    encode = episode_module.encode_frames
    episode_module.encode_frames = _timed("observation", totals, encode)
    search = sensor_base.near_pairs
    sensor_base.near_pairs = _timed("neighbour search", totals, search)
    team = make_team(policy)
    team.reset(dict(zip(env.agents, policy_seeds(seed, len(env.agents)), strict=True)))
    steps = 0
    try:
        while env.agents:
            start = time.perf_counter()
            batch = env.observation_batch()
            middle = time.perf_counter()
            actions = team.act_batch(batch)
            end = time.perf_counter()
            totals["observation batch"] += middle - start
            totals["policy"] += end - middle
            env.step_array(actions)  # what the evaluation runner calls
            totals["env step"] += time.perf_counter() - end
            steps += 1
    finally:
        episode_module.encode_frames = encode
        sensor_base.near_pairs = search
    inner = sum(totals[k] for k in INNER_PHASES)
    timers = sum(totals[k + "#"] for k in INNER_PHASES) * timer_cost_s()
    totals["env step"] -= timers  # the unprofiled step: without the wrappers' own cost
    totals["env bookkeeping (arrivals, records, agents)"] = totals["env step"] - inner
    totals["profiler cost taken off the env step"] = timers
    return {k: v / steps * 1e6 for k, v in totals.items() if not k.endswith("#")}


def _warm_up(tasks: list[EpisodeTask]) -> None:
    """Pool initializer: a 1 s episode of each task, so no timed episode loads the kernels."""
    for task in tasks:
        run_episode(replace(task, env={**task.env, "duration_s": 1.0}))


def _episode_seconds(task: EpisodeTask) -> tuple[str, float]:
    """One episode's perception model and its wall time in the worker (made, run, summarised)."""
    start = time.perf_counter()
    run_episode(task)
    return task.env["perception"]["model"], time.perf_counter() - start


def interleaved(
    names: list[str], models: list[str], episodes: int, duration_s: float, workers: int
) -> dict[str, float]:
    """Seconds of episode work per perception model, the models' episodes run interleaved.

    The protocol's episodes (seed ``k`` for episode ``k``, as the evaluation runner gives them)
    for every model, ordered episode by episode so that each model's episodes are spread over
    the whole run: a machine whose speed swings for minutes at a time (shared cores) then slows
    every model alike, which back-to-back runs of minutes each do not. Each episode's time is
    measured in its worker, from making the env to its summary, after every kind of episode
    ran once for a second in that worker (loading the compiled kernels).
    """
    tasks = [
        EpisodeTask(
            scenario="roaming",
            policy=name,
            policy_params={},
            label=name,
            index=k,
            seed=k,
            env={"perception": {"model": model}, "duration_s": duration_s},
        )
        for k in range(episodes)
        for name in names
        for model in models
    ]
    work: dict[str, float] = defaultdict(float)
    context = multiprocessing.get_context("spawn")
    kinds = tasks[: len(names) * len(models)]  # one per policy and model
    with context.Pool(max(workers, 1), initializer=_warm_up, initargs=(kinds,)) as pool:
        for model, seconds in pool.imap_unordered(_episode_seconds, tasks):
            work[model] += seconds
    return dict(work)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument(
        "--fraction", type=float, default=1.0, help="share of each episode's 3600 s"
    )
    parser.add_argument("--episodes", type=int, default=120)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--policies", default="orca,corca")
    parser.add_argument("--backend", choices=("process", "ray"), default="process")
    parser.add_argument("--address", help="--backend ray: a cluster (default: a local Ray)")
    parser.add_argument(
        "--no-breakdown", action="store_true", help="skip the per-step cost profile"
    )
    parser.add_argument(
        "--profile-repeats",
        type=int,
        default=3,
        help="profiled episodes per policy; each phase reports its fastest (a shared machine's"
        " busy moments inflate single runs)",
    )
    parser.add_argument(
        "--perception", default="exact", help="perception models to run in turn, e.g. exact,sonar"
    )
    parser.add_argument(
        "--interleave",
        action="store_true",
        help="run the --perception models' episodes interleaved and compare their summed episode"
        " times (robust to a machine whose speed swings for minutes), instead of one protocol"
        " after the other",
    )
    args = parser.parse_args()
    duration = 3600.0 * args.fraction
    names = [p for p in args.policies.split(",") if p]
    models = [m for m in args.perception.split(",") if m]
    if args.profile_repeats < 1:
        parser.error(f"--profile-repeats={args.profile_repeats}: expected an integer >= 1")
    if not models:
        parser.error("--perception: give at least one model, e.g. exact or exact,sonar")
    if args.interleave:
        start = time.perf_counter()
        work = interleaved(names, models, args.episodes, duration, args.workers)
        print(
            f"protocol, interleaved: {len(names)} policies x {args.episodes} episodes x"
            f" {duration:.0f} s per perception model, {args.workers} workers,"
            f" {time.perf_counter() - start:.1f} s wall in all"
        )
        for model in models:
            print(f"  {model}: {work[model]:9.1f} s of episode work")
        for model in models[1:]:
            print(f"episode work {model} / {models[0]}: {work[model] / work[models[0]]:.3f}")
        return
    walls: dict[str, float] = {}
    for model in models:
        experiment = Experiment(
            name="protocol_benchmark",
            scenario="roaming",
            policies=tuple(PolicySpec(n) for n in names),
            episodes=args.episodes,
            duration_s=duration,
            env={"perception": {"model": model}},
            video_s=0.0,
        )
        with tempfile.TemporaryDirectory() as out:
            start = time.perf_counter()
            summary = evaluate(
                experiment,
                out,
                workers=args.workers,
                plots_on=False,
                video=False,
                backend=args.backend,
                address=args.address,
            )
            wall = walls[model] = time.perf_counter() - start
        simulated = duration * args.episodes * len(names)
        steps = simulated / 0.1
        print(
            f"protocol ({model} perception): {len(names)} policies x {args.episodes} episodes"
            f" x {duration:.0f} s, 8 robots"
        )
        where = f"{args.workers} workers, {args.backend} backend"
        print(f"  wall time            {wall:9.1f} s ({wall / 60:.1f} min) with {where}")
        print(f"  simulated / wall     {simulated / wall:9.0f} s/s")
        print(f"  env steps / s        {steps / wall:9.0f} (all workers)")
        for name in names:
            agg = summary[name]
            speed = agg["mean_speed_mps"]
            print(f"  {name}: deadlocks {agg['deadlocks']:.0f}, mean speed {speed:.3f} m/s")
    first = next(iter(walls))
    for model, wall in list(walls.items())[1:]:
        print(f"wall time {model} / {first}: {wall / walls[first]:.2f}")
    for name, model in [(n, m) for n in names for m in models] if not args.no_breakdown else ():
        runs = [breakdown(name, 300.0, model) for _ in range(args.profile_repeats)]
        best = {phase: min(run[phase] for run in runs) for phase in runs[0] if runs[0][phase]}
        print(
            f"per-step cost, {name}, {model} perception (one 300 s episode in this process,"
            f" fastest of {args.profile_repeats} per phase), microseconds:"
        )
        for phase, us in sorted(best.items(), key=lambda kv: -kv[1]):
            print(f"  {phase:40s} {us:8.1f}")


if __name__ == "__main__":
    main()
