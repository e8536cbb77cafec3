"""Per-step cost of ORCA for 8 robots: ours (numba) against RVO2 (pyrvo), same scenes, same process.

Usage: ``python benchmarks/orca.py [repeats]``. A jittered 8-robot antipodal swap next to a wall
is run once in pyrvo and its states are recorded; then each side recomputes the new velocities
of every recorded step: pyrvo sets the preferred velocities, runs ``do_step`` and reads the
velocities back; ours computes all 8 new velocities from per-robot neighbour arrays, either in
one batched kernel call or with one :func:`compute_velocity` call per robot. The median over
repeats of the mean per-step time is printed, with the ratio ours / pyrvo.
"""

from __future__ import annotations

import statistics
import sys
import time

import numpy as np
import pyrvo

from corca_env.policies.goal_seek import preferred_velocity
from corca_env.policies.orca import (
    ObstacleSet,
    OrcaParams,
    compute_new_velocities,
    compute_velocity,
)

N, STEPS, DT, RADIUS, SPEED = 8, 120, 0.1, 0.45, 0.7
PARAMS = OrcaParams()
WALL = np.array([[-4.5, -3.8], [4.5, -3.8]])


def new_simulator(positions: np.ndarray) -> pyrvo.RVOSimulator:
    p = PARAMS
    sim = pyrvo.RVOSimulator(
        DT, p.neighbor_dist, p.max_neighbors, p.time_horizon, p.time_horizon_obst, RADIUS, SPEED
    )
    for xy in positions:
        sim.add_agent(tuple(xy))
    sim.add_obstacle([tuple(v) for v in WALL])
    sim.process_obstacles()
    return sim


def record() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Start positions and, per step, positions, velocities and preferred velocities."""
    rng = np.random.default_rng(0)
    angle = np.linspace(0.0, 2.0 * np.pi, N, endpoint=False)
    start = 3.0 * np.column_stack([np.cos(angle), np.sin(angle)]) + rng.uniform(-0.05, 0.05, (N, 2))
    start = start.astype(np.float32).astype(np.float64)
    sim = new_simulator(start)
    pos, vel, pref = (np.zeros((STEPS, N, 2)) for _ in range(3))
    for s in range(STEPS):
        for i in range(N):
            pos[s, i] = sim.get_agent_position(i).to_tuple()
            vel[s, i] = sim.get_agent_velocity(i).to_tuple()
            pref[s, i] = preferred_velocity(pos[s, i], -start[i], SPEED, 1.0)
            sim.set_agent_pref_velocity(i, tuple(pref[s, i]))
        sim.do_step()
    return start, pos, vel, pref


def time_pyrvo(start: np.ndarray, pref: np.ndarray) -> float:
    sim = new_simulator(start)
    prefs = [[tuple(v) for v in step] for step in pref]
    t0 = time.perf_counter()
    for step in prefs:
        for i, v in enumerate(step):
            sim.set_agent_pref_velocity(i, v)
        sim.do_step()
        [sim.get_agent_velocity(i).to_tuple() for i in range(N)]
    return (time.perf_counter() - t0) / STEPS


def per_robot_inputs(pos: np.ndarray, vel: np.ndarray, pref: np.ndarray) -> tuple:
    """Per step: the (N, 8) states, (N, N-1, 5) neighbour arrays and the per-robot list."""
    states, neighbors = [], []
    for s in range(STEPS):
        rows = np.column_stack([pos[s], vel[s], np.full(N, RADIUS)])
        states.append(
            np.column_stack([pos[s], vel[s], pref[s], np.full(N, RADIUS), np.full(N, SPEED)])
        )
        neighbors.append(np.stack([np.delete(rows, i, axis=0) for i in range(N)]))
    return states, neighbors


def time_batched(states: list, neighbors: list, obstacles: ObstacleSet) -> float:
    counts = np.full(N, N - 1)
    shares = np.full((N, N - 1), 0.5)
    p = PARAMS
    args = (obstacles.vertices, obstacles.links, p.neighbor_dist, p.max_neighbors)
    horizons = (p.time_horizon, p.time_horizon_obst, DT)
    t0 = time.perf_counter()
    for st, nb in zip(states, neighbors, strict=True):
        compute_new_velocities(st, nb, counts, shares, *args, *horizons)
    return (time.perf_counter() - t0) / STEPS


def time_per_robot(states: list, neighbors: list, obstacles: ObstacleSet) -> float:
    split = [[(s[0:2], s[2:4], s[4:6]) for s in st] for st in states]
    rows = [list(nb) for nb in neighbors]
    t0 = time.perf_counter()
    for agents, nb in zip(split, rows, strict=True):
        for (p, v, q), own in zip(agents, nb, strict=True):
            compute_velocity(p, v, q, RADIUS, SPEED, own, obstacles, PARAMS, DT)
    return (time.perf_counter() - t0) / STEPS


def main(repeats: int = 15) -> None:
    start, pos, vel, pref = record()
    states, neighbors = per_robot_inputs(pos, vel, pref)
    obstacles = ObstacleSet.from_polygons([WALL])
    ours = compute_new_velocities(
        states[5], neighbors[5], np.full(N, N - 1), np.full((N, N - 1), 0.5),
        obstacles.vertices, obstacles.links, PARAMS.neighbor_dist, PARAMS.max_neighbors,
        PARAMS.time_horizon, PARAMS.time_horizon_obst, DT,
    )  # fmt: skip
    agreement = np.abs(ours - vel[6]).max()
    runs: dict[str, list[float]] = {"pyrvo": [], "batched": [], "per_robot": []}
    for _ in range(repeats):
        runs["pyrvo"].append(time_pyrvo(start, pref))
        runs["batched"].append(time_batched(states, neighbors, obstacles))
        runs["per_robot"].append(time_per_robot(states, neighbors, obstacles))
    med = {k: statistics.median(v) * 1e6 for k, v in runs.items()}
    print(f"ORCA, {N} robots + 1 wall, {STEPS} steps x {repeats} repeats (median of means)")
    print(f"  max |ours - pyrvo| on a recorded step: {agreement:.1e} m/s")
    print(f"  pyrvo (set prefs + do_step + read)     {med['pyrvo']:7.2f} us/step")
    print(f"  ours, batched kernel (1 call)          {med['batched']:7.2f} us/step")
    print(f"  ours, compute_velocity x {N} (Python)    {med['per_robot']:7.2f} us/step")
    print(f"  ratio batched / pyrvo                  {med['batched'] / med['pyrvo']:7.2f}")
    print(f"  ratio per-robot / pyrvo                {med['per_robot'] / med['pyrvo']:7.2f}")


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:2]))
