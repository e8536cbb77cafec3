"""ORCA and C-ORCA on exact, noisy and sonar-only perception, per scenario.

Every cell is one :class:`~corca_env.evaluation.Experiment` (a scenario, both policies on the
same seeds ``0 .. seeds-1``, diff drive) run with :func:`corca_env.evaluation.evaluate`; the
per-episode summaries it writes (``episodes.jsonl``) are tabulated here, one markdown table per
scenario. Perception variants:

- ``exact``: the simulator's state (the standard ORCA assumption);
- ``exact_noise``: plus 0.02 m position and 0.02 m/s velocity Gaussian noise;
- ``sonar_ray``: each robot's own sonar tracker, ``single_ray`` sonar;
- ``sonar_cone``: the same on the ``cone`` sonar;
- ``sonar_cone_noisy``: ``cone`` with 0.02 m range noise and 5 % dropouts.

Columns: mean success rate, robot and wall contacts (sums over the seeds), halt deadlocks
(sum), group stalls (sum), mean speed, and for the sonar variants the estimator's recall within
2.5 m (line of sight), median position and velocity errors of matched estimates and ghosts per
robot-step (means of the per-episode values).

Usage: ``python benchmarks/perception_study.py [--seeds 50] [--workers 2]
[--scenarios antipodal,crossing] [--variants exact,sonar_ray] [--policies orca,corca]
[--duration S] [--tracker JSON] [--corca-params JSON] [--out DIR]``. ``--tracker '{"near_m":
0}'`` overrides ``perception.tracker`` fields of the sonar variants (ablations);
``--corca-params '{"rules": {"echo_brake_guard": true}}'`` sets C-ORCA's parameters.
``--out`` keeps the runs (and resumes them: reuse a folder only with the same code); by default
they go to a temporary folder.
"""

from __future__ import annotations

import argparse
import json
import math
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
from json_args import json_object

from corca_env.evaluation import Experiment, PolicySpec, evaluate

SCENARIOS = (
    "antipodal",
    "antipodal_jittered",
    "corridor_headon",
    "crossing",
    "doorway",
    "overtaking",
    "random_arena",
)
VARIANTS: dict[str, dict[str, Any]] = {
    "exact": {},
    "exact_noise": {"perception": {"position_noise_std_m": 0.02, "velocity_noise_std_mps": 0.02}},
    "sonar_ray": {"perception": {"model": "sonar"}, "sonar": {"model": "single_ray"}},
    "sonar_cone": {"perception": {"model": "sonar"}, "sonar": {"model": "cone"}},
    "sonar_cone_noisy": {
        "perception": {"model": "sonar"},
        "sonar": {"model": "cone", "noise_std_m": 0.02, "dropout_prob": 0.05},
    },
}
POLICIES = {"orca": "ORCA", "corca": "C-ORCA"}
COLUMNS = (
    ("success", "success_rate", "mean", "{:.2f}"),
    ("robot contacts", "robot_contacts", "sum", "{:.0f}"),
    ("wall contacts", "wall_contacts", "sum", "{:.0f}"),
    ("halt deadlocks", "deadlocks", "sum", "{:.0f}"),
    ("group stalls", "group_stalls", "sum", "{:.0f}"),
    ("mean speed m/s", "mean_speed_mps", "mean", "{:.3f}"),
    ("recall", "estimator_recall_2p5m", "mean", "{:.3f}"),
    ("pos err m", "estimator_position_error_median_m", "mean", "{:.3f}"),
    ("vel err m/s", "estimator_velocity_error_median_mps", "mean", "{:.3f}"),
    ("ghosts", "estimator_ghosts_per_robot_step", "mean", "{:.3f}"),
)


def experiment(
    scenario: str,
    variant: str,
    policies: list[str],
    seeds: int,
    duration: float | None,
    tracker: dict[str, Any] | None = None,
    corca_params: dict[str, Any] | None = None,
) -> Experiment:
    """Both policies on one scenario and perception variant, seeds ``0 .. seeds-1``."""
    env = {"robot": {"drive": "diff"}, **VARIANTS[variant]}
    if tracker and env.get("perception", {}).get("model") == "sonar":
        env["perception"] = {**env["perception"], "tracker": dict(tracker)}
    return Experiment(
        name=f"perception_{variant}",
        scenario=scenario,
        policies=tuple(
            PolicySpec(p, dict(corca_params or {}) if p == "corca" else {}, POLICIES[p])
            for p in policies
        ),
        episodes=seeds,
        duration_s=duration,
        seed=0,
        env=env,
        video_s=0.0,
    )


def cell(episodes: list[dict[str, Any]], key: str, how: str) -> float:
    """Sum or mean of one summary key over episodes (undefined values left out)."""
    values = [float(e[key]) for e in episodes if e.get(key) is not None]
    if not values:
        return math.nan
    return float(np.sum(values) if how == "sum" else np.mean(values))


def table(scenario: str, rows: list[tuple[str, str, list[dict[str, Any]]]]) -> str:
    """One scenario's markdown table: a row per (policy, perception)."""
    head = ["policy", "perception", "n", *(c[0] for c in COLUMNS)]
    lines = [f"### {scenario}", "", "| " + " | ".join(head) + " |"]
    lines.append("|" + "---|" * len(head))
    for policy, variant, episodes in rows:
        cells = [policy, variant, str(len(episodes))]
        for _, key, how, fmt in COLUMNS:
            value = cell(episodes, key, how)
            cells.append("n/a" if math.isnan(value) else fmt.format(value))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=50)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--scenarios", default=",".join(SCENARIOS))
    parser.add_argument("--variants", default=",".join(VARIANTS))
    parser.add_argument("--policies", default=",".join(POLICIES))
    parser.add_argument("--duration", type=float, default=None, help="override episode length")
    parser.add_argument("--tracker", default="{}", help="JSON overrides of perception.tracker")
    parser.add_argument(
        "--corca-params", default="{}", help="JSON C-ORCA parameters (as a policy's params)"
    )
    parser.add_argument("--out", default=None, help="keep the runs here (default: a temp dir)")
    args = parser.parse_args()
    out = Path(args.out or tempfile.mkdtemp(prefix="perception_study_"))
    policies = args.policies.split(",")
    tracker = json_object(parser, "--tracker", args.tracker, "tracker fields")
    corca_params = json_object(parser, "--corca-params", args.corca_params, "C-ORCA parameters")
    started = time.perf_counter()
    print(
        f"seeds 0..{args.seeds - 1}, diff drive, duration "
        f"{args.duration or 'per scenario'}, tracker overrides {tracker}, "
        f"C-ORCA parameters {corca_params}, runs in {out}",
        flush=True,
    )
    for scenario in args.scenarios.split(","):
        rows = []
        for variant in args.variants.split(","):
            folder = out / scenario / variant
            evaluate(
                experiment(
                    scenario, variant, policies, args.seeds, args.duration, tracker, corca_params
                ),
                folder,
                workers=args.workers,
                video=False,
                plots_on=False,
            )
            lines = (folder / "episodes.jsonl").read_text().splitlines()
            episodes = [json.loads(line) for line in lines if line]
            for p in policies:
                mine = [e for e in episodes if e["policy"] == POLICIES[p]]
                rows.append((POLICIES[p], variant, mine))
        print(table(scenario, sorted(rows, key=lambda r: r[0] != "ORCA")) + "\n", flush=True)
    print(f"wall time {time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main()
