"""ORCA's new velocity for one agent, or for a batch of independent agents, from its own inputs.

:func:`compute_new_velocity` is the numba kernel (RVO2's ``Agent::computeNeighbors`` followed by
``Agent::computeNewVelocity``); :func:`compute_velocity` is its documented Python entry point;
:func:`compute_new_velocities` runs the kernel for many agents in one call for throughput.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from corca_env.policies.orca.linear_program import linear_program2, linear_program3
from corca_env.policies.orca.lines import (
    ObstacleSet,
    add_agent_lines,
    add_obstacle_lines,
    select_agent_neighbors,
    select_obstacle_neighbors,
)
from corca_env.policies.orca.params import OrcaParams

AGENT_FIELDS = ("px", "py", "vx", "vy", "pref_vx", "pref_vy", "radius", "max_speed")
"""Columns of the per-agent state rows taken by :func:`compute_new_velocities`."""


@njit(cache=True)
def build_lines(
    position: np.ndarray,
    velocity: np.ndarray,
    radius: float,
    max_speed: float,
    neighbors: np.ndarray,
    responsibility: np.ndarray,
    vertices: np.ndarray,
    links: np.ndarray,
    neighbor_dist: float,
    max_neighbors: int,
    time_horizon: float,
    time_horizon_obst: float,
    time_step: float,
) -> tuple[np.ndarray, int]:
    """All ORCA lines of one agent, obstacle lines first.

    Follows RVO2's ``Agent::computeNeighbors`` and the line part of ``computeNewVelocity``.
    Obstacle edges within ``time_horizon_obst * max_speed + radius`` and the ``max_neighbors``
    nearest agents within ``neighbor_dist`` are selected as RVO2 does.

    Args:
        position: Own centre, shape ``(2,)``.
        velocity: Own current velocity, shape ``(2,)``.
        radius: Own disc radius.
        max_speed: Speed limit (sets the obstacle search range).
        neighbors: Other agents, rows ``(px, py, vx, vy, radius)`` in absolute world terms.
        responsibility: Share of the avoidance taken for each neighbour row (0.5 = RVO2).
        vertices: :attr:`ObstacleSet.vertices`.
        links: :attr:`ObstacleSet.links`.
        neighbor_dist: Agents closer than this are considered.
        max_neighbors: At most this many nearest agents are considered.
        time_horizon: Agent velocity-obstacle horizon.
        time_horizon_obst: Obstacle velocity-obstacle horizon.
        time_step: Step used to resolve already-overlapping agents.

    Returns:
        ``(lines, num_obst_lines)``: lines shape ``(n, 4)``, the first ``num_obst_lines`` from
        obstacles.
    """
    px = position[0]
    py = position[1]
    vx = velocity[0]
    vy = velocity[1]
    n_vertices = vertices.shape[0]
    edges = np.empty(n_vertices, dtype=np.int64)
    edge_dist = np.empty(n_vertices)
    reach = time_horizon_obst * max_speed + radius
    n_edges = select_obstacle_neighbors(px, py, vertices, links, reach * reach, edges, edge_dist)
    k = min(neighbors.shape[0], max(max_neighbors, 0))
    chosen = np.empty(k, dtype=np.int64)
    chosen_dist = np.empty(k)
    n_agents = select_agent_neighbors(
        px, py, neighbors, neighbor_dist, max_neighbors, chosen, chosen_dist
    )
    lines = np.empty((n_edges + n_agents, 4))
    n_obst = add_obstacle_lines(
        px, py, vx, vy, radius, time_horizon_obst, vertices, links, edges[:n_edges], lines
    )
    n = add_agent_lines(
        px,
        py,
        vx,
        vy,
        radius,
        time_horizon,
        time_step,
        neighbors,
        responsibility,
        chosen[:n_agents],
        lines,
        n_obst,
    )
    return lines[:n], n_obst


@njit(cache=True)
def compute_new_velocity(
    position: np.ndarray,
    velocity: np.ndarray,
    pref_velocity: np.ndarray,
    radius: float,
    max_speed: float,
    neighbors: np.ndarray,
    responsibility: np.ndarray,
    vertices: np.ndarray,
    links: np.ndarray,
    neighbor_dist: float,
    max_neighbors: int,
    time_horizon: float,
    time_horizon_obst: float,
    time_step: float,
) -> tuple[float, float]:
    """New velocity of one agent (RVO2 ``Agent::computeNeighbors`` + ``computeNewVelocity``).

    Builds the lines with :func:`build_lines`, solves :func:`linear_program2` towards the
    preferred velocity and, if that is infeasible, :func:`linear_program3`. Arguments are those
    of :func:`build_lines` plus ``pref_velocity`` (shape ``(2,)``).

    Returns:
        The new velocity ``(x, y)``.
    """
    lines, n_obst = build_lines(
        position,
        velocity,
        radius,
        max_speed,
        neighbors,
        responsibility,
        vertices,
        links,
        neighbor_dist,
        max_neighbors,
        time_horizon,
        time_horizon_obst,
        time_step,
    )
    fail, rx, ry = linear_program2(lines, max_speed, pref_velocity[0], pref_velocity[1], False)
    if fail < lines.shape[0]:
        rx, ry = linear_program3(lines, n_obst, fail, max_speed, rx, ry)
    return rx, ry


@njit(cache=True)
def compute_new_velocities(
    states: np.ndarray,
    neighbors: np.ndarray,
    counts: np.ndarray,
    responsibilities: np.ndarray,
    vertices: np.ndarray,
    links: np.ndarray,
    neighbor_dist: float,
    max_neighbors: int,
    time_horizon: float,
    time_horizon_obst: float,
    time_step: float,
) -> np.ndarray:
    """New velocities of ``N`` independent agents in one call (for benchmarks and throughput).

    Agent ``i`` is computed by :func:`compute_new_velocity` from ``states[i]`` and
    ``neighbors[i, :counts[i]]`` only (plus the shared static obstacles), so the batch is
    exactly ``N`` decentralized calls: nothing of agent ``j`` reaches agent ``i`` except what
    agent ``i``'s own neighbour array holds.

    Args:
        states: Shape ``(N, 8)``, :data:`AGENT_FIELDS` rows.
        neighbors: Shape ``(N, K, 5)``: agent ``i``'s perceived neighbours, absolute
            ``(px, py, vx, vy, radius)``, padded beyond ``counts[i]``.
        counts: Shape ``(N,)``: valid rows of each agent's neighbour array.
        responsibilities: Shape ``(N, K)``: agent ``i``'s share for each of its neighbours.
        vertices: :attr:`ObstacleSet.vertices`.
        links: :attr:`ObstacleSet.links`.
        neighbor_dist: As in :func:`compute_new_velocity`.
        max_neighbors: Same.
        time_horizon: Same.
        time_horizon_obst: Same.
        time_step: Same.

    Returns:
        Shape ``(N, 2)`` new velocities.
    """
    out = np.empty((states.shape[0], 2))
    for i in range(states.shape[0]):
        out[i, 0], out[i, 1] = compute_new_velocity(
            states[i, 0:2],
            states[i, 2:4],
            states[i, 4:6],
            states[i, 6],
            states[i, 7],
            neighbors[i, : counts[i]],
            responsibilities[i, : counts[i]],
            vertices,
            links,
            neighbor_dist,
            max_neighbors,
            time_horizon,
            time_horizon_obst,
            time_step,
        )
    return out


def compute_velocity(
    position: ArrayLike,
    velocity: ArrayLike,
    pref_velocity: ArrayLike,
    radius: float,
    max_speed: float,
    neighbors: ArrayLike,
    obstacles: Sequence[ArrayLike] | ObstacleSet,
    params: OrcaParams,
    time_step: float,
    *,
    responsibility: ArrayLike | None = None,
) -> np.ndarray:
    """ORCA's new velocity for one holonomic disc agent, exactly as RVO2 computes it.

    A pure function of its arguments: it reads only this agent's state, what it perceives of
    its neighbours and the static obstacles. ``params.radius``, ``params.max_speed`` and the
    policy extras are not used here: pass the resolved ``radius`` and ``max_speed``.

    Args:
        position: Own centre ``(x, y)``, metres.
        velocity: Own current velocity, m/s.
        pref_velocity: Preferred velocity, m/s.
        radius: Own disc radius ORCA plans with.
        max_speed: Speed limit; the result has norm at most this.
        neighbors: Shape ``(k, 5)``: other agents, absolute ``(px, py, vx, vy, radius)``; the
            ``params.max_neighbors`` nearest closer than ``params.neighbor_dist`` are used.
        obstacles: An :class:`ObstacleSet`, or ``(m, 2)`` vertex arrays in RVO2 convention
            (counter-clockwise polygons; two vertices make a wall segment). Edges within
            ``time_horizon_obst * max_speed + radius`` are used. Pass an :class:`ObstacleSet`
            built once when the obstacles are static.
        params: Neighbour selection and horizons.
        time_step: Control step, used to resolve agents that already overlap.
        responsibility: Shape ``(k,)``: share of the avoidance this agent takes for each
            neighbour row; ``None`` is RVO2's reciprocal 0.5 for all (C-ORCA changes it).

    Returns:
        New velocity, shape ``(2,)``.
    """
    obstacle_set = _as_obstacle_set(obstacles)
    rows = _neighbor_rows(neighbors)
    vx, vy = compute_new_velocity(
        np.asarray(position, dtype=np.float64),
        np.asarray(velocity, dtype=np.float64),
        np.asarray(pref_velocity, dtype=np.float64),
        float(radius),
        float(max_speed),
        rows,
        check_responsibility(responsibility, len(rows)),
        obstacle_set.vertices,
        obstacle_set.links,
        params.neighbor_dist,
        params.max_neighbors,
        params.time_horizon,
        params.time_horizon_obst,
        float(time_step),
    )
    return np.array([vx, vy])


def compute_lines(
    position: ArrayLike,
    velocity: ArrayLike,
    radius: float,
    max_speed: float,
    neighbors: ArrayLike,
    obstacles: Sequence[ArrayLike] | ObstacleSet,
    params: OrcaParams,
    time_step: float,
    *,
    responsibility: ArrayLike | None = None,
) -> tuple[np.ndarray, int]:
    """The ORCA lines :func:`compute_velocity` solves, for inspection and tests.

    Arguments are those of :func:`compute_velocity` (without the preferred velocity).

    Returns:
        ``(lines, num_obst_lines)``: rows ``(point_x, point_y, direction_x, direction_y)``,
        obstacle lines first.
    """
    obstacle_set = _as_obstacle_set(obstacles)
    rows = _neighbor_rows(neighbors)
    lines, n_obst = build_lines(
        np.asarray(position, dtype=np.float64),
        np.asarray(velocity, dtype=np.float64),
        float(radius),
        float(max_speed),
        rows,
        check_responsibility(responsibility, len(rows)),
        obstacle_set.vertices,
        obstacle_set.links,
        params.neighbor_dist,
        params.max_neighbors,
        params.time_horizon,
        params.time_horizon_obst,
        float(time_step),
    )
    return lines, int(n_obst)


def _as_obstacle_set(obstacles: Sequence[ArrayLike] | ObstacleSet) -> ObstacleSet:
    return obstacles if isinstance(obstacles, ObstacleSet) else ObstacleSet.from_polygons(obstacles)


def check_responsibility(responsibility: ArrayLike | None, count: int) -> np.ndarray:
    """Shares ``(count,)`` in ``[0, 1]`` (``None``: RVO2's 0.5 each), or ``ValueError``."""
    if responsibility is None:
        return np.full(count, 0.5)
    shares = np.asarray(responsibility, dtype=np.float64).reshape(-1)
    if shares.shape != (count,):
        raise ValueError(f"responsibility: expected shape ({count},), got {shares.shape}")
    if not np.all((shares >= 0.0) & (shares <= 1.0)):
        raise ValueError(f"responsibility: shares must lie in [0, 1], got {shares.tolist()}")
    return shares


def _neighbor_rows(neighbors: ArrayLike) -> np.ndarray:
    rows = np.asarray(neighbors, dtype=np.float64)
    if rows.ndim != 2:
        rows = rows.reshape(-1, 5)
    if rows.shape[1] != 5:
        raise ValueError(f"neighbors: expected shape (k, 5), got {rows.shape}")
    return rows
