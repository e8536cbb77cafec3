"""Cost of the sonar tracker: microseconds per 8-robot step beside the env step, same process.

Records a C-ORCA episode's inputs first, then times :meth:`SonarTracker.update` over them and
``env.step_array`` on the same episode (actions replayed), and prints both and their ratio.
Usage: ``python benchmarks/sonar_tracker.py [--scenario crossing] [--model single_ray]
[--steps 600] [--runs 5]``.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import corca_env
from corca_env.physics.robot import footprint_corners
from corca_env.policies.team import make_team
from corca_env.sensors.sonar_tracker import SonarTracker


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--scenario", default="crossing")
    parser.add_argument("--model", default="single_ray")
    parser.add_argument("--steps", type=int, default=600)
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    env = corca_env.parallel_env(args.scenario, sonar={"model": args.model}, max_cycles=args.steps)
    env.reset(seed=0)
    team = make_team("corca")
    team.reset({agent: 0 for agent in env.agents})
    inputs, actions = [], []
    while env.agents and len(env.agents) == env.num_robots:
        batch = env.observation_batch()
        poses = np.column_stack((batch.positions_world, batch.headings_rad))
        inputs.append((batch.sonar_ranges_m, poses, batch.velocities_world))
        actions.append(team.act_batch(batch))
        env.step_array(actions[-1])
    config = env.config
    tracker = SonarTracker(
        config.perception.tracker, config.sonar, config.robot.radius_m,
        footprint_corners(config.robot), env.spec.walls, env.num_robots, config.sim.dt_s,
    )  # fmt: skip
    active = np.ones(env.num_robots, dtype=bool)
    tracker.update(*inputs[0], active)  # compile
    track_us, env_us = [], []
    for _ in range(args.runs):
        tracker.reset()
        started = time.perf_counter()
        for ranges, poses, velocities in inputs:
            tracker.update(ranges, poses, velocities, active)
        track_us.append((time.perf_counter() - started) / len(inputs) * 1e6)
        env.reset(seed=0)
        started = time.perf_counter()
        for action in actions:
            env.step_array(action)
        env_us.append((time.perf_counter() - started) / len(actions) * 1e6)
    mine, theirs = statistics.median(track_us), statistics.median(env_us)
    print(f"{args.scenario}, {args.model}, {env.num_robots} robots, {len(inputs)} steps")
    print(f"  tracker.update   {mine:8.1f} us per step")
    print(f"  env.step_array   {theirs:8.1f} us per step")
    print(f"  ratio            {mine / theirs:8.3f}")


if __name__ == "__main__":
    main()
