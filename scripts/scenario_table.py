"""Success, contacts, deadlocks and time per scenario and drive for one or more policies.

Each cell runs ``--seeds`` episodes (seeds 0..n-1) of a registered scenario through the
evaluation API on ``--workers`` processes and prints one Markdown row: success rate, robot-robot
and robot-wall contacts (totals), deadlocks (total), mean time to goal and mean speed.
Example (issue 3's table): ``python scripts/scenario_table.py --policies orca --seeds 20``.
"""

from __future__ import annotations

import argparse
import multiprocessing
from typing import Any

import numpy as np

from corca_env.evaluation.rollout import EpisodeTask, run_episode

SCENARIOS = "antipodal,antipodal_jittered,crossing,random_arena"


def _row(results: list[dict[str, Any]]) -> str:
    ttg = [r["time_to_goal_s"] for r in results if r["time_to_goal_s"] == r["time_to_goal_s"]]
    return " | ".join(
        (
            f"{np.mean([r['success_rate'] for r in results]):.3f}",
            f"{np.mean([r['success_rate'] == 1.0 for r in results]):.2f}",
            str(sum(r["robot_contacts"] for r in results)),
            str(sum(r["wall_contacts"] for r in results)),
            str(sum(r["deadlocks"] for r in results)),
            f"{np.mean(ttg):.1f}" if ttg else "n/a",
            f"{np.mean([r['mean_speed_mps'] for r in results]):.3f}",
        )
    )


def main() -> None:
    """Run every (policy, drive, scenario) cell and print the table."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--policies", default="orca")
    parser.add_argument("--scenarios", default=SCENARIOS)
    parser.add_argument("--drives", default="omni,diff")
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--position-noise-m", type=float, default=0.0)
    args = parser.parse_args()
    perception = {"position_noise_std_m": args.position_noise_m}
    drives = args.drives.split(",")
    env_of = {drive: {"robot": {"drive": drive}, "perception": perception} for drive in drives}
    cells = [
        (policy, scenario, drive)
        for policy in args.policies.split(",")
        for drive in drives
        for scenario in args.scenarios.split(",")
    ]
    tasks = [
        EpisodeTask(scenario, policy, {}, policy, seed, seed, env=env_of[drive])
        for policy, scenario, drive in cells
        for seed in range(args.seeds)
    ]
    with multiprocessing.get_context("spawn").Pool(args.workers) as pool:
        results = pool.map(run_episode, tasks)
    print(
        "| policy | drive | scenario | success | all arrived | robot contacts | wall contacts"
        " | deadlocks | time to goal (s) | mean speed (m/s) |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for k, (policy, scenario, drive) in enumerate(cells):
        chunk = results[k * args.seeds : (k + 1) * args.seeds]
        print(f"| {policy} | {drive} | {scenario} | {_row(chunk)} |")
    print(f"{args.seeds} seeds per row; totals over the seeds; time to goal over arrived robots.")


if __name__ == "__main__":
    main()
