"""Per-step cost of the env loops, this checkout against another one, back to back.

Exports ``--against`` (a git revision, default ``HEAD~1``) to a temporary folder and times, in
fresh subprocesses of this interpreter alternating old and new, six loops of 8 robots: the
README quick start on ``roaming`` (PettingZoo dicts, ORCA team), the array path
(``observation_batch`` + ORCA team + ``step_array``), the same with the C-ORCA team, the
C-ORCA team alone over one episode's recorded batches, ``step_array`` alone with zero actions,
and the training runner's copy (``CopyRunner.step``, SB3's side of the env, random actions on
``random_arena``; agent-steps/s = 8e6 / us).
Prints microseconds per step (best of ``--repeats``) and new / old ratios; ``--clock cpu`` times
the process's CPU time instead of the wall clock (steadier while other work shares the machine).

    python benchmarks/step_speed.py --against eb43b9f
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

PROBE = r"""
import json, sys, time
import numpy as np
import corca_env
from corca_env.policies.team import make_team

steps = int(sys.argv[1])
clock = time.process_time if sys.argv[2] == "cpu" else time.perf_counter
env = corca_env.parallel_env("roaming", max_cycles=steps)
team = make_team("orca")
corca = make_team("corca")

def dicts():
    env.reset(seed=0)
    team.reset({a: 0 for a in env.agents})
    while env.agents:
        batch = env.observation_batch()
        env.step(dict(zip(batch.agents, team.act_batch(batch))))

def arrays():
    env.reset(seed=0)
    team.reset({a: 0 for a in env.agents})
    while env.agents:
        env.step_array(team.act_batch(env.observation_batch()))

def corca_arrays():
    env.reset(seed=0)
    corca.reset({a: 0 for a in env.agents})
    while env.agents:
        env.step_array(corca.act_batch(env.observation_batch()))

recorded = []

def corca_policy():  # act_batch alone, over one episode's batches (recorded on first call)
    if not recorded:
        env.reset(seed=0)
        corca.reset({a: 0 for a in env.agents})
        while env.agents:
            recorded.append(env.observation_batch())
            env.step_array(corca.act_batch(recorded[-1]))
    corca.reset({a: 0 for a in recorded[0].agents})
    for batch in recorded:
        corca.act_batch(batch)

def bare():
    env.reset(seed=0)
    zeros = np.zeros((env.num_robots, 2))
    while env.agents:
        env.step_array(zeros)

from corca_env.training.copies import CopyRunner, EnvSpec

runner = CopyRunner(EnvSpec("random_arena", env={"max_cycles": steps}))
rng = np.random.default_rng(0)
noise = rng.uniform(-1, 1, (steps, runner.num_slots, 2))

def training():
    runner.seed(0)
    runner.reset()
    for k in range(steps):
        runner.step(noise[k])

out = {}
for name, loop in (("quick start (dicts + ORCA)", dicts), ("arrays + ORCA", arrays),
                   ("arrays + C-ORCA", corca_arrays), ("C-ORCA policy alone", corca_policy),
                   ("step_array alone", bare),
                   ("training copy (random actions)", training)):
    loop()  # warm-up: compiled kernels loaded
    start = clock()
    loop()
    out[name] = (clock() - start) / steps * 1e6
print(json.dumps(out))
"""


def export(revision: str, folder: Path) -> None:
    archive = folder / "tree.tar"
    subprocess.run(["git", "-C", str(ROOT), "archive", "-o", str(archive), revision], check=True)
    with tarfile.open(archive) as tar:
        tar.extractall(folder / "tree", filter="data")


def probe(tree: Path, steps: int, clock: str) -> dict[str, float]:
    env = {**os.environ, "PYTHONPATH": str(tree)}
    result = subprocess.run(
        [sys.executable, "-c", PROBE, str(steps), clock], env=env, cwd=tree, check=True,
        capture_output=True, text=True,
    )  # fmt: skip
    return dict(json.loads(result.stdout.strip().splitlines()[-1]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--against", default="HEAD~1", help="git revision to compare with")
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument(
        "--clock", choices=("wall", "cpu"), default="wall",
        help="cpu: the process's CPU time, steadier on a machine that other work shares",
    )  # fmt: skip
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        export(args.against, Path(tmp))
        old_tree = Path(tmp) / "tree"
        old: dict[str, float] = {}
        new: dict[str, float] = {}
        for _ in range(args.repeats):
            for tree, best in ((old_tree, old), (ROOT, new)):
                for name, us in probe(tree, args.steps, args.clock).items():
                    best[name] = min(us, best.get(name, float("inf")))
    print(
        f"8-robot roaming, {args.steps} steps, best of {args.repeats}, {args.clock} clock; "
        f"old = {args.against}"
    )
    print(f"{'loop':30s} {'old us':>9s} {'new us':>9s} {'new/old':>8s}")
    for name in new:
        print(f"{name:30s} {old[name]:9.1f} {new[name]:9.1f} {new[name] / old[name]:8.2f}")


if __name__ == "__main__":
    main()
