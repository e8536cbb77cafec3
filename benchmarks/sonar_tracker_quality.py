"""Quality of the sonar-only neighbour estimator, in ORCA and C-ORCA traffic.

The teams drive on exact perception (open loop) while a :class:`SonarTracker` is fed each
robot's own sonar and pose; its tables are scored against the truth every step. With
``--closed-loop`` the tracker's table replaces the batch's neighbours before the team acts, and
the episode's success and robot contacts are printed beside exact perception's.

Usage: ``python benchmarks/sonar_tracker_quality.py [--seeds 3] [--duration 60]
[--scenarios crossing,doorway] [--variants single_ray,cone,cone_noisy] [--policies orca,corca]
[--closed-loop] [--tracker name=value,...]`` (``--tracker`` overrides
``perception.tracker`` fields, for trying parameters without editing the defaults).
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from typing import Any

import numpy as np

import corca_env
from corca_env.config import EnvConfig
from corca_env.physics.robot import footprint_corners
from corca_env.policies.team import make_team
from corca_env.sensors.estimation_quality import EstimationQuality, first_returns
from corca_env.sensors.sonar import NUM_TRANSDUCERS, ray_pattern
from corca_env.sensors.sonar_tracker import SonarTracker

SCENARIOS = ("antipodal_jittered", "crossing", "random_arena", "doorway")
VARIANTS: dict[str, dict[str, Any]] = {
    "single_ray": {"model": "single_ray"},
    "cone": {"model": "cone"},
    "cone_noisy": {"model": "cone", "noise_std_m": 0.02, "dropout_prob": 0.05},
}


def run_episode(
    scenario: str,
    variant: str,
    policy: str,
    seed: int,
    duration_s: float,
    quality: EstimationQuality,
    closed_loop: bool,
    overrides: dict[str, float | int],
) -> dict[str, Any]:
    """One episode; scores the tracker into ``quality``; returns the episode summary."""
    env = corca_env.parallel_env(
        scenario, sonar=VARIANTS[variant], duration_s=duration_s,
        perception={"tracker": overrides},
    )  # fmt: skip
    env.reset(seed=seed)
    quality.reset_walls(env.spec.walls)
    config = env.config
    tracker = SonarTracker(
        config.perception.tracker, config.sonar, config.robot.radius_m,
        footprint_corners(config.robot), env.spec.walls, env.num_robots, config.sim.dt_s,
    )  # fmt: skip
    team = make_team(policy)
    team.reset({agent: seed for agent in env.agents})
    n = env.num_robots
    mounts, angles = ray_pattern(config.sonar)
    rays_body = np.column_stack((mounts, angles))
    per = len(angles) // NUM_TRANSDUCERS
    corners = footprint_corners(config.robot)
    walls = np.asarray(env.spec.walls, dtype=np.float64).reshape(-1, 4)
    while env.agents:
        batch = env.observation_batch()
        rows = np.array([int(a.split("_")[1]) for a in batch.agents])
        ranges, poses, velocities = np.zeros((n, 16)), np.zeros((n, 3)), np.zeros((n, 2))
        active = np.zeros(n, dtype=bool)
        ranges[rows] = batch.sonar_ranges_m  # each robot's own inputs only
        poses[rows, :2], poses[rows, 2] = batch.positions_world, batch.headings_rad
        velocities[rows] = batch.velocities_world
        active[rows] = True
        table, counts = tracker.update(ranges, poses, velocities, active)
        truth = env.core.world  # scoring only
        seen = first_returns(truth.poses, rays_body, per, walls, corners)
        quality.update(truth.poses[:, :2], truth.velocities, active, table, counts, seen)
        if closed_loop:
            batch = dataclasses.replace(batch, neighbors=table[rows], neighbor_counts=counts[rows])
        env.step_array(team.act_batch(batch))
    return env.episode_summary()


def _number(text: str) -> int | float:
    """``--tracker`` value: an integer where it reads as one, else a float (``1e-3`` too)."""
    try:
        return int(text)
    except ValueError:
        return float(text)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--duration", type=float, default=60.0)
    parser.add_argument("--scenarios", default=",".join(SCENARIOS))
    parser.add_argument("--variants", default=",".join(VARIANTS))
    parser.add_argument("--policies", default="orca,corca")
    parser.add_argument("--closed-loop", action="store_true")
    parser.add_argument("--tracker", default="")
    args = parser.parse_args()
    overrides = {
        name: _number(value)
        for name, value in (item.split("=") for item in args.tracker.split(",") if item)
    }
    header = (
        f"{'scenario':<19} {'sonar':<11} {'recall':>6} {'rec_all':>7} {'rec_vis':>7} "
        f"{'rec_1s':>6} {'pos_med':>7} "
        f"{'pos_p90':>7} "
        f"{'vel_med':>7} {'vel_p90':>7} {'ghosts':>6}"
    )
    if args.closed_loop:
        header += f" {'policy':>6} {'success':>7} {'contacts':>8}"
    print(header)
    started = time.perf_counter()
    for scenario in args.scenarios.split(","):
        for variant in args.variants.split(","):
            policies = args.policies.split(",")
            groups = [[p] for p in policies] if args.closed_loop else [policies]
            for group in groups:
                quality = EstimationQuality(dt_s=EnvConfig().sim.dt_s)
                success, contacts = [], 0
                for policy in group:
                    for seed in range(args.seeds):
                        summary = run_episode(
                            scenario, variant, policy, seed, args.duration, quality,
                            args.closed_loop, overrides,
                        )  # fmt: skip
                        success.append(summary.get("success_rate", float("nan")))
                        contacts += int(summary.get("robot_contacts", 0))
                s = quality.summary()
                line = (
                    f"{scenario:<19} {variant:<11} {s['recall_2p5m']:6.3f} "
                    f"{s['recall_2p5m_all']:7.3f} {s['recall_2p5m_visible']:7.3f} "
                    f"{s['recall_2p5m_seen_1s']:6.3f} "
                    f"{s['position_error_median_m']:7.3f} {s['position_error_p90_m']:7.3f} "
                    f"{s['velocity_error_median_mps']:7.3f} {s['velocity_error_p90_mps']:7.3f} "
                    f"{s['ghosts_per_robot_step']:6.3f}"
                )
                if args.closed_loop:
                    line += f" {group[0]:>6} {np.nanmean(success):7.2f} {contacts:8d}"
                print(line, flush=True)
    print(f"wall time {time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main()
