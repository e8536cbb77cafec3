"""Robot-steps per second as the crowd grows, against pyrvo (RVO2 C++) on the same crowd.

For N = 8, 32, 128, 256 robots in ``random_arena`` (its room grows with sqrt(N), so the density
stays the same) it times full env steps with sonar and perception driven by the batched ORCA
team, and pyrvo's ``do_step`` for N agents with the same radius, speed and neighbour settings.
Prints robot-steps/s, the per-robot cost relative to N = 8, and ours/pyrvo per robot-step.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import pyrvo

import corca_env
from corca_env.policies.orca import OrcaParams
from corca_env.policies.team import make_team


def ours(n: int, steps: int) -> float:
    """Seconds per env step (ORCA team + env step) with ``n`` robots."""
    env = corca_env.parallel_env(
        "random_arena", scenario_params={"num_robots": n, "duration_s": 1e6}, finish_mode="roam"
    )
    env.reset(seed=0)
    team = make_team("orca")
    team.reset(dict.fromkeys(env.agents))
    for _ in range(10):
        batch = env.observation_batch()
        env.step(dict(zip(batch.agents, team.act_batch(batch), strict=True)))
    start = time.perf_counter()
    for _ in range(steps):
        batch = env.observation_batch()
        env.step(dict(zip(batch.agents, team.act_batch(batch), strict=True)))
    return (time.perf_counter() - start) / steps


def rvo2(n: int, steps: int) -> float:
    """Seconds per pyrvo step (set preferred velocities, do_step, read) with ``n`` agents."""
    p = OrcaParams()
    side = 8.0 * np.sqrt(n / 8)
    rng = np.random.default_rng(0)
    sim = pyrvo.RVOSimulator()
    sim.set_time_step(0.1)
    goals = rng.uniform(-side / 2, side / 2, (n, 2))
    for x, y in rng.uniform(-side / 2, side / 2, (n, 2)):
        sim.add_agent(
            (float(x), float(y)), p.neighbor_dist, p.max_neighbors, p.time_horizon,
            p.time_horizon_obst, 0.49, 0.7, (0.0, 0.0),
        )  # fmt: skip
    start = time.perf_counter()
    for _ in range(steps):
        for i in range(n):
            pos = np.array(sim.get_agent_position(i).to_tuple())
            delta = goals[i] - pos
            dist = float(np.hypot(*delta))
            pref = delta / dist * 0.7 if dist > 0.3 else np.zeros(2)
            sim.set_agent_pref_velocity(i, (float(pref[0]), float(pref[1])))
        sim.do_step()
        [sim.get_agent_velocity(i).to_tuple() for i in range(n)]
    return (time.perf_counter() - start) / steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--sizes", default="8,32,128,256")
    parser.add_argument("--robot-steps", type=int, default=40000, help="per size and engine")
    args = parser.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    base = None
    columns = ("N", "robot-steps/s", "us/robot-step", "vs N=8", "pyrvo us/robot", "ours/pyrvo")
    print(" ".join(f"{c:>15}" for c in columns))
    for n in sizes:
        steps = max(20, args.robot_steps // n)
        mine = ours(n, steps) / n
        theirs = rvo2(n, steps) / n
        base = base or mine
        row = (
            f"{n}", f"{1 / mine:,.0f}", f"{mine * 1e6:.1f}", f"{mine / base:.2f}",
            f"{theirs * 1e6:.1f}", f"{mine / theirs:.2f}",
        )  # fmt: skip
        print(" ".join(f"{c:>15}" for c in row))
    print("ours: full env step (physics, sonar, perception, metrics) + ORCA for every robot;")
    print("pyrvo: ORCA only, no physics or sensing, Python glue per agent as any user has it.")


if __name__ == "__main__":
    main()
