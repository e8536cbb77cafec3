"""Memory of one long roaming episode: resident set size as simulated time goes on.

Runs one 3600 s roaming episode with the batched ORCA team (metrics on, no trajectory kept) and
prints the resident set size every 600 simulated seconds and the peak, so that growth with
episode length would show. Linux only (reads ``/proc/self/status``).
"""

from __future__ import annotations

import argparse
import resource

import corca_env
from corca_env.policies.team import make_team


def rss_mib() -> float:
    """Current resident set size of this process, MiB."""
    with open("/proc/self/status", encoding="ascii") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    raise RuntimeError("no VmRSS line in /proc/self/status")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--duration-s", type=float, default=3600.0)
    parser.add_argument("--policy", default="orca")
    args = parser.parse_args()
    env = corca_env.parallel_env("roaming", duration_s=args.duration_s)
    env.reset(seed=0)
    team = make_team(args.policy)
    team.reset(dict.fromkeys(env.agents))
    every = round(600.0 / env.config.sim.dt_s)
    print(f"{'simulated s':>12} {'RSS MiB':>9}")
    print(f"{0:12.0f} {rss_mib():9.1f}")
    step = 0
    while env.agents:
        batch = env.observation_batch()
        env.step(dict(zip(batch.agents, team.act_batch(batch), strict=True)))
        step += 1
        if step % every == 0:
            print(f"{step * env.config.sim.dt_s:12.0f} {rss_mib():9.1f}")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"peak RSS {peak:.1f} MiB; goals reached {env.episode_summary()['goals_reached']}")


if __name__ == "__main__":
    main()
