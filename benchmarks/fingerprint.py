"""Behaviour fingerprint: hashes of trajectories and episode summaries, to show a change is exact.

Runs every shipped scenario for a few seeds with each reference policy and ``roaming`` for
``--roaming-episodes`` x ``--roaming-s`` per policy, through the public API only (so an older
checkout runs it too), and prints one SHA-256 per run plus an overall digest. Two checkouts with
the same digest produced the same observations, actions and summaries, bit for bit. Undefined
summary values (NaN or None) hash alike.

    python benchmarks/fingerprint.py --out /tmp/new.json
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import time
from typing import Any

import numpy as np
from json_args import json_object

import corca_env
from corca_env.policies.team import make_team, policy_seeds

SCENARIOS = (
    "antipodal", "antipodal_jittered", "corridor_headon", "crossing", "doorway", "overtaking",
    "random_arena",
)  # fmt: skip


def _plain(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in sorted(value.items())}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, float) and math.isnan(value):
        return None
    if isinstance(value, np.generic):
        return _plain(value.item())
    return value


IGNORED: set[str] = set()
"""Summary keys left out of the digests (``--ignore-keys``: metrics the older checkout lacks)."""


POLICY_PARAMS: dict[str, dict[str, Any]] = {}
"""Parameters per policy name (``--params``: e.g. a rule switched off, to show it restores the old
behaviour)."""

ENV_OVERRIDES: dict[str, Any] = {}
"""Env config overrides for every run (``--env``: e.g. the omni drive or sonar perception)."""


def run(scenario: str, policy: str, seed: int, **overrides: Any) -> tuple[str, dict[str, Any]]:
    """Digest of one episode (flat observations, actions, rewards) and its summary."""
    env = corca_env.parallel_env(scenario, **ENV_OVERRIDES, **overrides)
    env.reset(seed=seed)
    team = make_team(policy, **POLICY_PARAMS.get(policy, {}))
    team.reset(dict(zip(env.agents, policy_seeds(seed, len(env.agents)), strict=True)))
    digest = hashlib.sha256()
    while env.agents:
        batch = env.observation_batch()
        actions = team.act_batch(batch)
        step = env.step_array(actions)
        for array in (batch.flat, batch.neighbors, actions, step.rewards, step.observations):
            digest.update(np.ascontiguousarray(array).tobytes())
    summary = {k: v for k, v in _plain(env.episode_summary()).items() if k not in IGNORED}
    digest.update(json.dumps(summary, sort_keys=True).encode())
    return digest.hexdigest(), summary


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--roaming-episodes", type=int, default=10)
    parser.add_argument("--roaming-s", type=float, default=600.0)
    parser.add_argument("--policies", default="orca,corca,goal_seek")
    parser.add_argument("--out", help="write the per-run digests here (JSON)")
    parser.add_argument("--ignore-keys", default="", help="summary keys to leave out, a,b,...")
    parser.add_argument(
        "--params",
        default="{}",
        help="policy parameters as JSON by policy name, e.g. "
        '\'{"corca": {"rules": {"squeeze": false}}}\'',
    )
    parser.add_argument(
        "--env",
        default="{}",
        help='env config overrides for every run as JSON, e.g. \'{"robot": {"drive": "omni"}}\'',
    )
    args = parser.parse_args()
    IGNORED.update(k for k in args.ignore_keys.split(",") if k)
    params = json_object(parser, "--params", args.params, "objects by policy name")
    if not all(isinstance(v, dict) for v in params.values()):
        parser.error(f"--params: {args.params!r} is not a JSON object of objects by policy name")
    POLICY_PARAMS.update(params)
    ENV_OVERRIDES.update(json_object(parser, "--env", args.env, "env config overrides"))
    start = time.perf_counter()
    runs: dict[str, str] = {}
    policies = args.policies.split(",")
    for policy in policies:
        for scenario in SCENARIOS:
            for seed in range(args.seeds):
                runs[f"{scenario}/{policy}/{seed}"] = run(scenario, policy, seed, max_cycles=300)[0]
        for seed in range(args.roaming_episodes):
            key = f"roaming/{policy}/{seed}"
            runs[key] = run("roaming", policy, seed, duration_s=args.roaming_s)[0]
    overall = hashlib.sha256(json.dumps(runs, sort_keys=True).encode()).hexdigest()
    for key, value in runs.items():
        print(f"{key:40s} {value[:16]}")
    print(f"overall {overall}  ({len(runs)} runs, {time.perf_counter() - start:.0f} s)")
    if args.out:
        with open(args.out, "w", encoding="utf-8") as handle:
            json.dump({"overall": overall, "runs": runs}, handle, indent=1)


if __name__ == "__main__":
    main()
