"""Does ORCA itself clear the standard scenarios? RVO2 (pyrvo) against our kernel, kinematically.

Usage: ``python benchmarks/orca_oracle_scenarios.py [--seeds 20] [--jitters 0.05,0.2,0.5]
[--corridor-widths 2.0,2.2]``.

For each scenario and seed the env builds the episode (starts, goals, walls); then two
kinematic simulations run it for the scenario's duration at the env's 0.1 s step, without
physics, sensing or drive dynamics: RVO2 through ``pyrvo`` (``do_step``), and our
:func:`~corca_env.policies.orca.compute_new_velocities`. Both use ``configs/policies/orca.yaml``
(radius = robot radius + safety margin, v_max 0.7 m/s) and the same goal seeking; a robot within
the env's goal tolerance has arrived and is given a zero preferred velocity. Printed per scenario:
the runs in which every robot arrived, and the mean share of robots that arrived. The jitter
sweep reruns ``antipodal`` with larger start jitters; ``--corridor-widths`` runs ``corridor_headon``
at those widths (only then). This separates what is ORCA's (both
deadlock) from what is our port's or the env's (only ours, or only in the env).
"""

from __future__ import annotations

import argparse

import numpy as np
import pyrvo

import corca_env
from corca_env.config import configs_dir
from corca_env.policies.goal_seek import preferred_velocities
from corca_env.policies.orca import ObstacleSet, OrcaParams, compute_new_velocities

PARAMS = OrcaParams.from_yaml(configs_dir() / "policies" / "orca.yaml")
SPEED, DT = 0.7, 0.1


def episode(
    scenario: str, seed: int, jitter_m: float | None, width_m: float | None = None
) -> tuple[np.ndarray, ...]:
    """Starts ``(N, 2)``, goals ``(N, 2)``, walls ``(W, 2, 2)`` and (radius, tolerance, steps)."""
    params: dict[str, float] = {} if jitter_m is None else {"jitter_m": jitter_m}
    if width_m is not None:
        params["width_m"] = width_m
    env = corca_env.parallel_env(scenario, scenario_params=params)
    env.reset(seed=seed)
    spec = env.spec
    radius = env.config.robot.radius_m + PARAMS.safety_margin_m
    steps = round(spec.duration_s / DT)
    facts = np.array([radius, env.config.goal_tolerance_m, steps])
    return spec.starts[:, :2].copy(), spec.waypoints[:, 0].copy(), spec.walls.copy(), facts


def run_rvo2(starts: np.ndarray, goals: np.ndarray, walls: np.ndarray, facts: np.ndarray) -> int:
    """Robots that arrived in RVO2's own simulation."""
    radius, tolerance, steps = float(facts[0]), float(facts[1]), int(facts[2])
    p = PARAMS
    sim = pyrvo.RVOSimulator(
        DT, p.neighbor_dist, p.max_neighbors, p.time_horizon, p.time_horizon_obst, radius, SPEED
    )
    for xy in starts:
        sim.add_agent(tuple(xy))
    for wall in walls:
        sim.add_obstacle([tuple(v) for v in wall])
    sim.process_obstacles()
    n = len(starts)
    arrived = np.zeros(n, dtype=bool)
    for _ in range(steps):
        positions = np.array([sim.get_agent_position(i).to_tuple() for i in range(n)])
        arrived |= np.hypot(*(positions - goals).T) <= tolerance
        if arrived.all():
            break
        pref = preferred_velocities(positions, goals, np.full(n, SPEED), p.slowdown_dist_m)
        pref[arrived] = 0.0
        for i in range(n):
            sim.set_agent_pref_velocity(i, tuple(pref[i]))
        sim.do_step()
    return int(arrived.sum())


def run_ours(starts: np.ndarray, goals: np.ndarray, walls: np.ndarray, facts: np.ndarray) -> int:
    """Robots that arrived with our kernel, every robot seeing every other exactly."""
    radius, tolerance, steps = float(facts[0]), float(facts[1]), int(facts[2])
    p = PARAMS
    n = len(starts)
    obstacles = ObstacleSet.from_segments(walls)
    positions, velocities = starts.copy(), np.zeros((n, 2))
    arrived = np.zeros(n, dtype=bool)
    others = np.array([[j for j in range(n) if j != i] for i in range(n)])
    for _ in range(steps):
        arrived |= np.hypot(*(positions - goals).T) <= tolerance
        if arrived.all():
            break
        pref = preferred_velocities(positions, goals, np.full(n, SPEED), p.slowdown_dist_m)
        pref[arrived] = 0.0
        states = np.column_stack(
            (positions, velocities, pref, np.full(n, radius), np.full(n, SPEED))
        )
        rows = np.column_stack((positions, velocities, np.full(n, radius)))[others]
        velocities = compute_new_velocities(
            states, rows, np.full(n, n - 1), np.full((n, n - 1), 0.5), obstacles.vertices,
            obstacles.links, p.neighbor_dist, p.max_neighbors, p.time_horizon,
            p.time_horizon_obst, DT,
        )  # fmt: skip
        positions = positions + velocities * DT
    return int(arrived.sum())


def report(
    label: str, scenario: str, seeds: int, jitter_m: float | None, width_m: float | None = None
) -> None:
    """One table row: runs with every robot arrived, and the mean share arrived, per side."""
    counts: dict[str, list[int]] = {"rvo2": [], "ours": []}
    n = 0
    for seed in range(seeds):
        case = episode(scenario, seed, jitter_m, width_m)
        n = len(case[0])
        counts["rvo2"].append(run_rvo2(*case))
        counts["ours"].append(run_ours(*case))
    cells = []
    for side in ("rvo2", "ours"):
        arrived = np.array(counts[side])
        cells += [f"{int((arrived == n).sum())}/{seeds}", f"{arrived.mean() / n:.2f}"]
    print(f"| {label} | " + " | ".join(cells) + " |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--jitters", default="0.05,0.1,0.2,0.3,0.5")
    parser.add_argument("--corridor-widths", default="", help="corridor_headon widths, a,b,...")
    args = parser.parse_args()
    print(
        "| case | RVO2 all arrived | RVO2 share arrived | ours all arrived | ours share arrived |"
    )
    print("|---|---|---|---|---|")
    if args.corridor_widths:
        for width in (float(w) for w in args.corridor_widths.split(",")):
            report(f"corridor_headon {width:.1f} m", "corridor_headon", args.seeds, None, width)
        return
    for scenario in ("antipodal", "antipodal_jittered", "crossing", "random_arena"):
        report(scenario, scenario, args.seeds, None)
    for jitter in (float(j) for j in args.jitters.split(",") if j):
        report(f"antipodal, jitter +-{jitter:.2f} m", "antipodal", args.seeds, jitter)


if __name__ == "__main__":
    main()
