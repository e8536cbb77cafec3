"""Cost of :meth:`EpisodeMetrics.update` per control step, quiet and with a halted cluster.

Robots stand on a 3 m grid and drive at 0.5 m/s in random directions; in the *cluster* case the
first four stand still in a 0.9 m square, so they halt, form one overlapping cluster and end in a
deadlock. Each figure is the median over several runs of the mean µs per update. Two references
are measured in the same process: a bare ``np.hypot`` over the same velocity arrays (the floor of
any numpy call) and one step of ``corca_env.parallel_env("roaming")`` (8 robots, random actions),
the budget the metrics must fit in. Usage: ``python benchmarks/metrics.py [--runs 7]``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from functools import partial

import numpy as np

import corca_env
from corca_env.config import MonitorConfig, RobotConfig
from corca_env.data_types import EpisodeSetup, StepRecord
from corca_env.metrics import EpisodeMetrics

DT = 0.1
CYCLE = 64  # distinct records, replayed in a loop


def scene(n: int, cluster: bool, seed: int) -> tuple[EpisodeSetup, list[StepRecord]]:
    """An episode setup and ``CYCLE`` step records of ``n`` robots (see the module docstring)."""
    rng = np.random.default_rng(seed)
    side = int(np.ceil(np.sqrt(n)))
    start = 3.0 * np.stack((np.arange(n) % side, np.arange(n) // side), axis=1).astype(float)
    heading = rng.uniform(-np.pi, np.pi, n)
    vel = 0.5 * np.stack((np.cos(heading), np.sin(heading)), axis=1)
    turn = rng.uniform(-0.5, 0.5, n)
    if cluster:
        start[:4] = [[0.0, 0.0], [0.9, 0.0], [0.0, 0.9], [0.9, 0.9]]
        vel[:4] = 0.0
        turn[:4] = 0.0
    goals = start + 50.0 * vel
    setup = EpisodeSetup(
        dt_s=DT,
        radii_m=np.full(n, RobotConfig().radius_m),
        max_speeds_mps=np.full(n, 0.7),
        starts_world=start.copy(),
        episodic=False,
    )
    flags = np.ones(n, dtype=bool), np.zeros(n, dtype=bool)
    records = [
        StepRecord(
            time_s=(k + 1) * DT,
            positions_world=start + vel * DT * (k + 1),
            velocities_world=vel.copy(),
            turn_rates_radps=turn.copy(),
            goals_world=goals.copy(),
            at_goal=flags[1].copy(),
            active=flags[0].copy(),
            arrived=flags[1].copy(),
            touching=flags[1].copy(),
            new_robot_contacts=0,
            new_wall_contacts=0,
        )
        for k in range(CYCLE)
    ]
    return setup, records


def per_call_us(call: Callable[[int], object], steps: int) -> float:
    """Mean wall-clock µs of ``call(k)`` over ``steps`` calls."""
    started = time.perf_counter()
    for k in range(steps):
        call(k)
    return (time.perf_counter() - started) / steps * 1e6


def metrics_us(n: int, cluster: bool, steps: int, run: int) -> float:
    """µs per update of a fresh :class:`EpisodeMetrics`, after 200 warm-up steps."""
    setup, records = scene(n, cluster, run)
    metrics = EpisodeMetrics(MonitorConfig(), setup)
    for k in range(200):
        metrics.update(records[k % CYCLE])
    return per_call_us(lambda k: metrics.update(records[k % CYCLE]), steps)


def hypot_us(n: int, steps: int, run: int) -> float:
    """µs per bare ``np.hypot`` over one record's velocity columns."""
    _, records = scene(n, False, run)
    columns = [(r.velocities_world[:, 0], r.velocities_world[:, 1]) for r in records]
    return per_call_us(lambda k: np.hypot(*columns[k % CYCLE]), steps)


def env_step_us(steps: int, run: int) -> float:
    """µs per step of the roaming env (8 robots) with random actions."""
    env = corca_env.parallel_env("roaming")
    env.reset(seed=run)
    space = env.action_space(env.possible_agents[0])
    rng = np.random.default_rng(run)
    actions = [
        {a: rng.uniform(space.low, space.high).astype(space.dtype) for a in env.possible_agents}
        for _ in range(CYCLE)
    ]
    for k in range(50):
        env.step(actions[k % CYCLE])
    return per_call_us(lambda k: env.step(actions[k % CYCLE]), steps)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=7)
    parser.add_argument("--steps", type=int, default=2000)
    args = parser.parse_args()

    def median(measure: Callable[[int], float]) -> float:
        return statistics.median(measure(run) for run in range(args.runs))

    env_us = median(partial(env_step_us, args.steps // 4))
    print(f"reference: roaming env step, 8 robots: {env_us:8.1f} µs")
    for n in (8, 256):
        floor = median(partial(hypot_us, n, args.steps))
        print(f"N={n}: bare np.hypot reference {floor:.2f} µs")
        for cluster in (False, True):
            us = median(partial(metrics_us, n, cluster, args.steps))
            label = "halted cluster" if cluster else "quiet"
            print(
                f"  EpisodeMetrics.update, {label:14s}: {us:7.2f} µs"
                f"  = {us / floor:5.1f} x np.hypot, {us / env_us:6.1%} of an env step"
            )


if __name__ == "__main__":
    main()
