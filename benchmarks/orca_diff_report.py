"""Error distribution of our ORCA against RVO2 (pyrvo) on random scenes, by category.

Usage: ``python benchmarks/orca_diff_report.py [scenes] [seed]``. Categories per agent:
``overlap`` (its disc overlaps another agent's), ``lp3`` (the linear program is infeasible and
the least-violation program decides), ``obstacle`` (at least one obstacle line).
"""

from __future__ import annotations

import sys

import numpy as np

from corca_env.testing.rvo2 import (
    agent_categories,
    our_new_velocities,
    random_scene,
    rvo2_new_velocities,
)


def summary(name: str, err: np.ndarray) -> str:
    """One table row: count, percentiles and fractions within tolerances."""
    if err.size == 0:
        return f"{name:<22} {0:>6}"
    pct = np.percentile(err, [50, 90, 99, 99.9, 100])
    within = [(err <= tol).mean() * 100 for tol in (1e-6, 1e-5, 1e-4, 1e-3)]
    cols = " ".join(f"{p:9.2e}" for p in pct) + " " + " ".join(f"{w:7.3f}" for w in within)
    return f"{name:<22} {err.size:>6} {cols}"


def main(scenes: int = 5000, seed: int = 0) -> None:
    rng = np.random.default_rng(seed)
    errors: list[np.ndarray] = []
    gaps: list[np.ndarray] = []
    cats: dict[str, list[np.ndarray]] = {"overlap": [], "lp3": [], "obstacle": []}
    for k in range(scenes):
        scene = random_scene(rng, with_obstacle=k % 2 == 1)
        ours, theirs = our_new_velocities(scene), rvo2_new_velocities(scene)
        errors.append(np.linalg.norm(ours - theirs, axis=1))
        flags, gap = agent_categories(scene, ours, theirs)
        gaps.append(gap)
        for key, value in flags.items():
            cats[key].append(value)
    err = np.concatenate(errors)
    flag = {key: np.concatenate(value) for key, value in cats.items()}
    print(f"{scenes} scenes, {err.size} agents, seed {seed}; |v_ours - v_rvo2| in m/s")
    head = " ".join(f"{h:>9}" for h in ("p50", "p90", "p99", "p99.9", "max"))
    tols = " ".join(f"{h:>7}" for h in ("%<=1e-6", "%<=1e-5", "%<=1e-4", "%<=1e-3"))
    print(f"{'category':<22} {'agents':>6} {head} {tols}")
    print(summary("all", err))
    for key, mask in flag.items():
        print(summary(key, err[mask]))
        print(summary(f"not {key}", err[~mask]))
    clean = ~flag["overlap"] & ~flag["lp3"]
    print(summary("no overlap, no lp3", err[clean]))
    print(summary("no overlap, lp3", err[~flag["overlap"] & flag["lp3"]]))
    gap = np.concatenate(gaps)[flag["lp3"]]
    print(
        f"LP3 objective (largest agent-line violation), ours - RVO2, m/s: min {gap.min():.2e}, "
        f"max {gap.max():.2e}, |gap| <= 1e-4 for {(np.abs(gap) <= 1e-4).mean() * 100:.3f} %"
    )


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:3]))
