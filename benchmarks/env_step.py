"""Env steps per second: 8 robots, random actions, sonar and perception on, rendering off.

Prints the median of several runs, and PettingZoo's ``pistonball_v6`` measured the same way in the
same process as a reference. Usage: ``python benchmarks/env_step.py [--runs 5] [--steps 3000]``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from typing import Any

import numpy as np

import corca_env


def steps_per_second(make_env: Callable[[], Any], steps: int, seed: int) -> float:
    """Wall-clock parallel-env steps per second with uniformly random actions."""
    env = make_env()
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    space = env.action_space(env.possible_agents[0])
    low, high = space.low, space.high
    actions = [
        {a: rng.uniform(low, high).astype(space.dtype) for a in env.possible_agents}
        for _ in range(64)
    ]
    started = time.perf_counter()
    for k in range(steps):
        env.step({a: actions[k % 64][a] for a in env.agents})
        if not env.agents:
            env.reset()
    return steps / (time.perf_counter() - started)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--scenario", default="roaming")
    args = parser.parse_args()

    def corca() -> Any:
        return corca_env.parallel_env(args.scenario, observation={"neighbors": 4})

    from pettingzoo.butterfly import pistonball_v6

    steps_per_second(corca, 200, 0)  # compile and warm up
    ours = [steps_per_second(corca, args.steps, run) for run in range(args.runs)]
    reference = [
        steps_per_second(lambda: pistonball_v6.parallel_env(), args.steps // 3, run)
        for run in range(args.runs)
    ]
    mine, theirs = statistics.median(ours), statistics.median(reference)
    print(f"corca_env {args.scenario}, 8 robots: {mine:8.0f} env steps/s")
    print(f"  = {8 * mine:,.0f} robot-steps/s")
    print(f"  runs: {', '.join(f'{v:.0f}' for v in ours)}")
    print(f"pistonball_v6 (reference): {theirs:8.0f} env steps/s")
    print(f"ratio corca_env / pistonball_v6: {mine / theirs:.2f}")


if __name__ == "__main__":
    main()
