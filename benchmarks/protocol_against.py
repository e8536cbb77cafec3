"""Wall time of one ``corca eval --experiment`` run, this checkout against another revision.

Exports ``--against`` (a git revision) to a temporary folder, warms both trees' compiled
kernels with the experiment's ``--quick`` version, then runs the full experiment with the old
tree and with this one back to back, each into a fresh report folder, with the same interpreter
and ``--workers``. Prints both wall times, their ratio, and which of the metrics both summaries
report (every one but the wall time) differ.

    python benchmarks/protocol_against.py --against eb43b9f
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from step_speed import ROOT, export


def run_eval(tree: Path, experiment: Path, out: Path, workers: int, quick: bool) -> float:
    """Seconds of wall time for ``corca eval`` from ``tree`` into ``out``."""
    command = [
        sys.executable, "-m", "corca_env.cli", "eval", "--experiment", str(experiment),
        "--workers", str(workers), "--out", str(out),
    ]  # fmt: skip
    if quick:
        command += ["--quick", "--no-video", "--no-plots"]
    env = {**os.environ, "PYTHONPATH": str(tree)}
    start = time.perf_counter()
    subprocess.run(command, env=env, cwd=tree, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--against", required=True, help="git revision to compare with")
    parser.add_argument("--experiment", default="configs/experiments/paper_table1.yaml", type=Path)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument(
        "--quick", action="store_true", help="time the experiment's --quick version instead"
    )
    args = parser.parse_args()
    experiment = (ROOT / args.experiment).resolve()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        export(args.against, folder)
        old_tree = folder / "tree"
        trees = {"old": old_tree, "new": ROOT}
        for name, tree in trees.items():  # compile (or load) each tree's kernels first
            run_eval(tree, experiment, folder / f"warm_{name}", args.workers, quick=True)
        walls = {}
        for name, tree in trees.items():
            walls[name] = run_eval(tree, experiment, folder / name, args.workers, args.quick)
            print(f"{name} ({args.against if name == 'old' else 'this checkout'}):"
                  f" {walls[name]:.1f} s", flush=True)  # fmt: skip
        summaries = [json.loads((folder / n / "summary.json").read_text()) for n in trees]
    print(f"{args.experiment}, --workers {args.workers}{' --quick' if args.quick else ''}")
    print(f"wall new / old: {walls['new'] / walls['old']:.2f}")
    differing = _differing(summaries[0], summaries[1])
    print(f"metrics that differ (of those both report): {', '.join(differing) or 'none'}")


def _differing(old: dict[str, Any], new: dict[str, Any]) -> list[str]:
    """``policy.metric`` of every metric both summaries report with different values."""
    out = []
    for policy in old.keys() & new.keys():
        shared = (old[policy].keys() & new[policy].keys()) - {"wall_time_s"}
        out += [f"{policy}.{k}" for k in sorted(shared) if old[policy][k] != new[policy][k]]
    return out


if __name__ == "__main__":
    main()
