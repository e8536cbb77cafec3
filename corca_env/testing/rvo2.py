"""Random ORCA scenes and RVO2's answer on them (through ``pyrvo``), for differential testing.

Inputs are rounded to float32 first, since RVO2 computes in float32: both sides then see the
same numbers and differ only by arithmetic precision. Each scene holds at most one obstacle
because RVO2's k-d tree splits edges that straddle another obstacle's line, which changes its
neighbour set (not its maths).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from corca_env.policies.orca.linear_program import linear_program2
from corca_env.policies.orca.params import OrcaParams
from corca_env.policies.orca.velocity import compute_lines, compute_velocity


@dataclass(frozen=True)
class Scene:
    """Agents (all arrays float32-representable float64) and at most one obstacle.

    Attributes:
        positions: Shape ``(N, 2)``.
        velocities: Shape ``(N, 2)``.
        pref_velocities: Shape ``(N, 2)``.
        radii: Shape ``(N,)``.
        max_speeds: Shape ``(N,)``.
        obstacles: ``(m, 2)`` vertex arrays (CCW box or 2-vertex wall), empty or one.
        params: Shared neighbour and horizon settings.
        time_step: Step of the simulator.
    """

    positions: np.ndarray
    velocities: np.ndarray
    pref_velocities: np.ndarray
    radii: np.ndarray
    max_speeds: np.ndarray
    obstacles: list[np.ndarray]
    params: OrcaParams
    time_step: float

    def neighbors_of(self, i: int) -> np.ndarray:
        """All other agents as absolute ``(px, py, vx, vy, r)`` rows."""
        rows = np.column_stack([self.positions, self.velocities, self.radii])
        return np.delete(rows, i, axis=0)

    def overlapping(self) -> np.ndarray:
        """Per agent: whether its disc overlaps another agent's, shape ``(N,)``."""
        gap = np.linalg.norm(self.positions[:, None] - self.positions[None], axis=-1)
        gap -= self.radii[:, None] + self.radii[None]
        np.fill_diagonal(gap, np.inf)
        return np.asarray((gap <= 0).any(axis=1))


def _f32(values: np.ndarray | float) -> np.ndarray:
    return np.asarray(values, dtype=np.float32).astype(np.float64)


def _in_disc(rng: np.random.Generator, n: int, radius: np.ndarray | float) -> np.ndarray:
    angle = rng.uniform(0.0, 2.0 * np.pi, n)
    length = np.sqrt(rng.uniform(0.0, 1.0, n)) * radius
    return np.column_stack([length * np.cos(angle), length * np.sin(angle)])


def random_scene(rng: np.random.Generator, with_obstacle: bool) -> Scene:
    """A random scene: 2-16 agents at varied density, speeds and settings, maybe an obstacle.

    Dense layouts give overlapping agents and infeasible programs (LP3); preferred velocities
    may exceed the speed limit; horizons, neighbour limits and the time step vary per scene.
    """
    n = int(rng.integers(2, 17))
    half = rng.uniform(1.5, 5.0)
    max_speeds = _f32(rng.uniform(0.3, 1.5, n))
    obstacles: list[np.ndarray] = []
    if with_obstacle:
        centre = rng.uniform(-0.5, 0.5, 2) * half
        if rng.random() < 0.5:
            ends = (
                centre + _in_disc(rng, 2, 0.2) + np.array([[-1.0], [1.0]]) * _in_disc(rng, 1, 2.5)
            )
            obstacles.append(_f32(ends))
        else:
            hx, hy = rng.uniform(0.2, 1.5, 2)
            box = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
            obstacles.append(_f32(centre + box))
    params = OrcaParams(
        neighbor_dist=float(_f32(rng.uniform(1.0, 8.0))),
        max_neighbors=int(rng.integers(1, 12)),
        time_horizon=float(_f32(rng.uniform(0.5, 5.0))),
        time_horizon_obst=float(_f32(rng.uniform(0.5, 5.0))),
    )
    return Scene(
        positions=_f32(rng.uniform(-half, half, (n, 2))),
        velocities=_f32(_in_disc(rng, n, max_speeds)),
        pref_velocities=_f32(_in_disc(rng, n, 1.5 * max_speeds)),
        radii=_f32(rng.uniform(0.1, 0.6, n)),
        max_speeds=max_speeds,
        obstacles=obstacles,
        params=params,
        time_step=float(_f32(rng.uniform(0.05, 0.25))),
    )


def rvo2_new_velocities(scene: Scene) -> np.ndarray:
    """New velocities after one ``do_step`` of RVO2 (pyrvo) on the scene, shape ``(N, 2)``."""
    import pyrvo

    p = scene.params
    sim = pyrvo.RVOSimulator()
    sim.set_time_step(scene.time_step)
    for i in range(len(scene.radii)):
        sim.add_agent(
            tuple(scene.positions[i]),
            p.neighbor_dist,
            p.max_neighbors,
            p.time_horizon,
            p.time_horizon_obst,
            float(scene.radii[i]),
            float(scene.max_speeds[i]),
            tuple(scene.velocities[i]),
        )
        sim.set_agent_pref_velocity(i, tuple(scene.pref_velocities[i]))
    for vertices in scene.obstacles:
        sim.add_obstacle([tuple(v) for v in vertices])
    sim.process_obstacles()
    sim.do_step()
    return np.array([sim.get_agent_velocity(i).to_tuple() for i in range(len(scene.radii))])


def our_new_velocities(scene: Scene) -> np.ndarray:
    """New velocities from :func:`compute_velocity`, one decentralized call per agent."""
    return np.array(
        [
            compute_velocity(
                scene.positions[i],
                scene.velocities[i],
                scene.pref_velocities[i],
                scene.radii[i],
                scene.max_speeds[i],
                scene.neighbors_of(i),
                scene.obstacles,
                scene.params,
                scene.time_step,
            )
            for i in range(len(scene.radii))
        ]
    )


def line_violations(lines: np.ndarray, velocity: np.ndarray) -> np.ndarray:
    """How far ``velocity`` lies on the forbidden (right) side of each line; <= 0 is satisfied."""
    to_point = lines[:, :2] - np.asarray(velocity, dtype=np.float64)
    return np.asarray(lines[:, 2] * to_point[:, 1] - lines[:, 3] * to_point[:, 0])


def agent_categories(
    scene: Scene, ours: np.ndarray, theirs: np.ndarray
) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Per-agent booleans (overlap, lp3, obstacle) and, for LP3 agents, the objective gap.

    The gap is the difference of the largest agent-line violation (LP3's objective) at our
    velocity and at RVO2's, 0 where LP3 is not used.
    """
    n = len(scene.radii)
    lp3 = np.zeros(n, dtype=bool)
    obstacle = np.zeros(n, dtype=bool)
    gap = np.zeros(n)
    for i in range(n):
        lines, n_obst = compute_lines(
            scene.positions[i],
            scene.velocities[i],
            scene.radii[i],
            scene.max_speeds[i],
            scene.neighbors_of(i),
            scene.obstacles,
            scene.params,
            scene.time_step,
        )
        pref = scene.pref_velocities[i]
        fail, _, _ = linear_program2(lines, scene.max_speeds[i], pref[0], pref[1], False)
        lp3[i] = fail < len(lines)
        obstacle[i] = n_obst > 0
        if lp3[i] and len(lines) > n_obst:
            agent_lines = lines[n_obst:]
            gap[i] = (
                line_violations(agent_lines, ours[i]).max()
                - line_violations(agent_lines, theirs[i]).max()
            )
    return {"overlap": scene.overlapping(), "lp3": lp3, "obstacle": obstacle}, gap
