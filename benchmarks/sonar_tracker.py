"""Cost of sonar perception: tracker, scoring and env step, microseconds per 8-robot step.

Records a C-ORCA episode (exact perception) first, then, in the same process:

- times :meth:`SonarTracker.update` over each step's own inputs;
- times :meth:`EstimationQuality.update` over the tracker's tables;
- replays the episode's actions through ``env.step_array`` with ``perception.model`` exact and
  sonar (same motion: perception does not move robots) and prints their ratio;
- runs whole closed-loop C-ORCA episodes (policy + env) on exact and on sonar perception and
  prints the wall-time ratio per step (the sonar protocol against the exact one).

Times are this process's CPU time (``time.process_time``), so that other jobs on a shared
machine inflate them less than wall time would; medians over ``--runs``.

Usage: ``python benchmarks/sonar_tracker.py [--scenario crossing] [--model single_ray]
[--steps 600] [--runs 5]``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from typing import Any

import numpy as np

import corca_env
from corca_env.physics.robot import footprint_corners
from corca_env.policies.team import make_team
from corca_env.sensors.estimation_quality import EstimationQuality
from corca_env.sensors.sonar_tracker import SonarTracker


def best_of(runs: int, body: Callable[[], int]) -> float:
    """Median over ``runs`` of CPU seconds per item (``body`` returns its item count)."""
    times = []
    for _ in range(runs):
        started = time.process_time()
        items = body()
        times.append((time.process_time() - started) / max(items, 1))
    return statistics.median(times)


def closed_loop(scenario: str, steps: int, perception: dict[str, Any], sonar: str) -> int:
    """One C-ORCA episode acting on ``perception``; returns its step count."""
    env = corca_env.parallel_env(
        scenario, perception=perception, sonar={"model": sonar}, max_cycles=steps
    )
    env.reset(seed=0)
    team = make_team("corca")
    team.reset({agent: 0 for agent in env.agents})
    count = 0
    while env.agents:
        env.step_array(team.act_batch(env.observation_batch()))
        count += 1
    return count


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--scenario", default="crossing")
    parser.add_argument("--model", default="single_ray")
    parser.add_argument("--steps", type=int, default=600)
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    envs = {
        model: corca_env.parallel_env(
            args.scenario,
            perception={"model": model},
            sonar={"model": args.model},
            max_cycles=args.steps,
        )
        for model in ("exact", "sonar")
    }
    env = envs["exact"]
    env.reset(seed=0)
    team = make_team("corca")
    team.reset({agent: 0 for agent in env.agents})
    inputs, actions, truth = [], [], []
    while env.agents and len(env.agents) == env.num_robots:
        batch = env.observation_batch()
        poses = np.column_stack((batch.positions_world, batch.headings_rad))
        inputs.append((batch.sonar_ranges_m, poses, batch.velocities_world))
        truth.append((batch.positions_world.copy(), batch.velocities_world.copy()))
        actions.append(team.act_batch(batch))
        env.step_array(actions[-1])
    config = env.config
    tracker = SonarTracker(
        config.perception.tracker, config.sonar, config.robot.radius_m,
        footprint_corners(config.robot), env.spec.walls, env.num_robots, config.sim.dt_s,
    )  # fmt: skip
    active = np.ones(env.num_robots, dtype=bool)
    tables = []
    for ranges, poses, velocities in inputs:
        tables.append(tracker.update(ranges, poses, velocities, active))

    def track() -> int:
        tracker.reset()
        for ranges, poses, velocities in inputs:
            tracker.update(ranges, poses, velocities, active)
        return len(inputs)

    def score() -> int:
        quality = EstimationQuality(env.spec.walls)
        for (positions, velocities), (table, counts) in zip(truth, tables, strict=True):
            quality.update(positions, velocities, active, table, counts)
        return len(tables)

    def replay(model: str) -> Callable[[], int]:
        def body() -> int:
            envs[model].reset(seed=0)
            for action in actions:
                envs[model].step_array(action)
            return len(actions)

        return body

    replay("sonar")()  # compile everything once
    closed_loop(args.scenario, 20, {"model": "sonar"}, args.model)
    track_s, score_s = best_of(args.runs, track), best_of(args.runs, score)
    exact_s, sonar_s = best_of(args.runs, replay("exact")), best_of(args.runs, replay("sonar"))
    loop = {
        model: best_of(
            max(args.runs // 2, 1),
            lambda model=model: closed_loop(  # type: ignore[misc]
                args.scenario, args.steps, {"model": model}, args.model
            ),
        )
        for model in ("exact", "sonar")
    }
    us = 1e6
    print(f"{args.scenario}, sonar {args.model}, {env.num_robots} robots, {len(inputs)} steps")
    print(f"  SonarTracker.update        {track_s * us:8.1f} us per step")
    print(f"  EstimationQuality.update   {score_s * us:8.1f} us per step")
    print(f"  env.step_array exact       {exact_s * us:8.1f} us per step")
    print(f"  env.step_array sonar       {sonar_s * us:8.1f} us per step")
    print(f"  ratio sonar / exact step   {sonar_s / exact_s:8.3f}")
    print(f"  closed loop exact          {loop['exact'] * us:8.1f} us per step (C-ORCA + env)")
    print(f"  closed loop sonar          {loop['sonar'] * us:8.1f} us per step (C-ORCA + env)")
    print(f"  ratio sonar / exact loop   {loop['sonar'] / loop['exact']:8.3f}")


if __name__ == "__main__":
    main()
