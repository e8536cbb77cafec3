"""C-ORCA against ORCA on the same seeds, and an ablation with each rule switched off in turn.

Usage: ``python benchmarks/corca_study.py [--seeds 50] [--ablation-seeds 10] [--workers 2]
[--drive diff] [--noisy] [--straight] [--finish-mode park]``. Every episode is
:func:`corca_env.evaluation.rollout.run_episode` of one registered scenario with policy ``orca``
or ``corca`` (default env: ``diff`` drive, exact perception; ``--noisy`` adds 0.02 m / 0.02 m/s
perception noise; ``--straight`` switches route guidance off for both; ``--finish-mode hold``
keeps arrived robots under their policy, see ``EnvConfig.finish_mode``). Tables: per scenario
the sum of deadlocks and robot-robot contacts, the mean success rate and mean speed over the
seeds, and C-ORCA's speed over ORCA's; then the ablation (deadlocks / mean success per variant).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from collections import defaultdict
from multiprocessing import Pool
from typing import Any

from corca_env.evaluation.rollout import EpisodeTask, run_episode
from corca_env.policies.corca import RuleSwitches

SCENARIOS = (
    "antipodal",
    "antipodal_jittered",
    "corridor_headon",
    "crossing",
    "doorway",
    "overtaking",
)
RULES = tuple(f.name for f in dataclasses.fields(RuleSwitches))
NOISE = {"position_noise_std_m": 0.02, "velocity_noise_std_mps": 0.02}


def variants(orca: dict[str, Any] | None = None) -> dict[str, tuple[str, dict[str, Any]]]:
    """Label -> (policy, params): ORCA, C-ORCA, C-ORCA with each rule toggled, with none.

    ``-rule`` switches off a rule that is on by default, ``+rule`` switches on one that is off.
    ``orca`` overrides the ORCA settings of every variant (C-ORCA's ``orca`` block).
    """
    orca = orca or {}
    defaults = RuleSwitches()
    table: dict[str, tuple[str, dict[str, Any]]] = {
        "orca": ("orca", dict(orca)),
        "corca": ("corca", {"orca": orca}),
    }
    for rule in RULES:
        on = getattr(defaults, rule)
        table[f"{'-' if on else '+'}{rule}"] = ("corca", {"orca": orca, "rules": {rule: not on}})
    table["-all"] = ("corca", {"orca": orca, "rules": dict.fromkeys(RULES, False)})
    return table


def run(task: EpisodeTask) -> dict[str, Any]:
    """One episode's summary (module-level so that worker processes can pickle it)."""
    return run_episode(task)


def tasks(
    labels: list[str], seeds: int, env: dict[str, Any], orca: dict[str, Any] | None = None
) -> list[EpisodeTask]:
    """Every (variant, scenario, seed) episode; seed ``k`` is the same for every variant."""
    table = variants(orca)
    return [
        EpisodeTask(scenario, table[label][0], table[label][1], label, k, k, env=env)
        for label in labels
        for scenario in SCENARIOS
        for k in range(seeds)
    ]


def aggregate(results: list[dict[str, Any]]) -> dict[tuple[str, str], dict[str, float]]:
    """Per (variant, scenario): sums of deadlocks and contacts, means of success and speed."""
    groups: dict[tuple[str, str], list[dict[str, Any]]] = defaultdict(list)
    for r in results:
        groups[(r["policy"], r["scenario"])].append(r)
    return {
        key: {
            "episodes": len(rows),
            "deadlocks": sum(r["deadlocks"] for r in rows),
            "contacts": sum(r["robot_contacts"] for r in rows),
            "success": sum(r["success_rate"] for r in rows) / len(rows),
            "speed": sum(r["mean_speed_mps"] for r in rows) / len(rows),
            "deadlocked_runs": sum(r["deadlocks"] > 0 for r in rows),
        }
        for key, rows in groups.items()
    }


def main_table(stats: dict[tuple[str, str], dict[str, float]]) -> str:
    """ORCA and C-ORCA side by side per scenario."""
    head = (
        f"{'scenario':<20}{'n':>4} | {'deadlocks':>9} {'contacts':>9} {'success':>13}"
        f" {'mean speed m/s':>15} | {'speed ratio':>11}"
    )
    lines = [head, f"{'':<24} | {'orca/corca':>9} {'orca/corca':>9} {'orca/corca':>13}", "-" * 90]
    for s in SCENARIOS:
        o, c = stats[("orca", s)], stats[("corca", s)]
        ratio = c["speed"] / o["speed"] if o["speed"] else math.nan
        lines.append(
            f"{s:<20}{int(c['episodes']):>4} | {int(o['deadlocks']):>4}/{int(c['deadlocks']):<4}"
            f" {int(o['contacts']):>4}/{int(c['contacts']):<4}"
            f" {o['success']:>6.3f}/{c['success']:<6.3f} {o['speed']:>7.3f}/{c['speed']:<7.3f}"
            f" | {ratio:>11.2f}"
        )
    return "\n".join(lines)


def ablation_table(stats: dict[tuple[str, str], dict[str, float]], labels: list[str]) -> str:
    """Deadlocks (runs with one) and mean success per variant and scenario."""
    lines = [
        "deadlocks [runs with >= 1] / success; '-rule' / '+rule': C-ORCA with the rule toggled",
        f"{'variant':<20}" + "".join(f"{s[:18]:>19}" for s in SCENARIOS),
    ]
    for label in labels:
        cells = []
        for s in SCENARIOS:
            st = stats[(label, s)]
            cells.append(
                f"{int(st['deadlocks']):>4} [{int(st['deadlocked_runs']):>2}] {st['success']:.2f}"
            )
        lines.append(f"{label:<20}" + "".join(f"{c:>19}" for c in cells))
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=50)
    parser.add_argument("--ablation-seeds", type=int, default=10)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--drive", choices=("diff", "omni"), default="diff")
    parser.add_argument("--noisy", action="store_true", help="0.02 m / 0.02 m/s perception noise")
    parser.add_argument(
        "--straight", action="store_true", help="both policies without route guidance"
    )
    parser.add_argument(
        "--finish-mode", choices=("park", "hold"), default="park", help="what arrived robots do"
    )
    args = parser.parse_args()
    orca = {"route_around_walls": False} if args.straight else {}
    env: dict[str, Any] = {"robot": {"drive": args.drive}, "finish_mode": args.finish_mode}
    if args.noisy:
        env["perception"] = NOISE
    ablation = [label for label in variants() if label not in ("orca",)]
    jobs = tasks(["orca", "corca"], args.seeds, env, orca)
    if args.ablation_seeds:
        jobs += tasks([a for a in ablation if a != "corca"], args.ablation_seeds, env, orca)
    with Pool(args.workers) as pool:
        results = pool.map(run, jobs, chunksize=1)
    stats = aggregate(results)
    noise = "noisy" if args.noisy else "exact"
    route = ", no route guidance" if args.straight else ""
    finish = f", finish_mode={args.finish_mode}"
    print(f"drive={args.drive}, perception={noise}{route}{finish}, seeds 0..{args.seeds - 1}")
    print(main_table(stats))
    if args.ablation_seeds:
        print(f"\nablation, seeds 0..{args.ablation_seeds - 1} (orca, corca: first seeds of above)")
        subset = [r for r in results if r["seed"] < args.ablation_seeds]
        sub_stats = aggregate(subset)
        print(ablation_table(sub_stats, ["orca", *ablation]))


if __name__ == "__main__":
    main()
