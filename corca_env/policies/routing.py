"""Route guidance around known wall ends: where to steer when the goal is behind a wall.

ORCA avoids walls only locally, so a robot whose straight line to the goal ends at a wall, or
grazes a door jamb, stops there: a local minimum (RVO2's own obstacle examples steer agents by a
roadmap for the same reason). Here each robot plans on a visibility graph of its known walls,
whose nodes lie around each wall end, ``offset`` from the walls (in a doorway: near its middle
and beside each jamb). A robot heads straight for its goal while the goal is in view with
``clearance`` to every wall, or while it is more than ``engage`` beyond ``offset`` from every
wall; otherwise, once a wall stands between it and the goal, for the first node of its shortest
route through nodes in view. Going straight until the wall (as a bug algorithm does) keeps a
crowd from converging on the door nodes from across the room. Only the robot's own position,
goal and known walls enter.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from corca_env.geometry import point_segment_m

LINE_OF_SIGHT_M = 1e-9
"""Least wall distance of a segment that counts as in view at all (it crosses no wall)."""


@njit(cache=True)
def _cross(ox: float, oy: float, ax: float, ay: float, bx: float, by: float) -> float:
    return (ax - ox) * (by - oy) - (ay - oy) * (bx - ox)


@njit(cache=True)
def segment_wall_distance(
    p: np.ndarray, q: np.ndarray, walls: np.ndarray, near: np.ndarray
) -> float:
    """Least distance between the segment ``p -> q`` and the walls where ``near`` (0 if crossing).

    Args:
        p: ``(2,)`` start.
        q: ``(2,)`` end.
        walls: ``(W, 4)`` segments ``(ax, ay, bx, by)``.
        near: ``(W,)`` bool, the walls to consider.
    """
    best = np.inf
    for w in range(walls.shape[0]):
        if not near[w]:
            continue
        ax, ay, bx, by = walls[w, 0], walls[w, 1], walls[w, 2], walls[w, 3]
        d1 = _cross(ax, ay, bx, by, p[0], p[1])
        d2 = _cross(ax, ay, bx, by, q[0], q[1])
        d3 = _cross(p[0], p[1], q[0], q[1], ax, ay)
        d4 = _cross(p[0], p[1], q[0], q[1], bx, by)
        if ((d1 > 0.0) != (d2 > 0.0)) and ((d3 > 0.0) != (d4 > 0.0)):
            return 0.0
        best = min(
            best,
            point_segment_m(p[0], p[1], ax, ay, bx, by),
            point_segment_m(q[0], q[1], ax, ay, bx, by),
            point_segment_m(ax, ay, p[0], p[1], q[0], q[1]),
            point_segment_m(bx, by, p[0], p[1], q[0], q[1]),
        )
    return best


@njit(cache=True)
def route_nodes(walls: np.ndarray, near: np.ndarray, offset: float) -> np.ndarray:
    """Nodes around each end of each wall where ``near``, kept if ``offset`` clear of all walls.

    Three per wall end ``E`` with ``u`` the wall direction out of ``E`` and ``n`` its normal:
    ``E + offset u`` (in a doorway: near its middle) and ``E + offset (u +- n)`` (beside the
    jamb, on either side of the wall), so that a route can turn round a wall end.

    Returns:
        ``(k, 2)`` node positions.
    """
    nodes = np.empty((6 * walls.shape[0], 2))
    k = 0
    for w in range(walls.shape[0]):
        if not near[w]:
            continue
        ax, ay, bx, by = walls[w, 0], walls[w, 1], walls[w, 2], walls[w, 3]
        length = math.hypot(bx - ax, by - ay)
        if length == 0.0:
            continue
        for end in range(2):
            sign = -1.0 if end == 0 else 1.0
            ux, uy = sign * (bx - ax) / length, sign * (by - ay) / length
            ex, ey = (ax, ay) if end == 0 else (bx, by)
            for side in (0.0, 1.0, -1.0):
                x = ex + offset * (ux - side * uy)
                y = ey + offset * (uy + side * ux)
                clear = np.inf
                for v in range(walls.shape[0]):
                    if near[v]:
                        wall = walls[v]
                        clear = min(
                            clear, point_segment_m(x, y, wall[0], wall[1], wall[2], wall[3])
                        )
                if clear >= offset * (1.0 - 1e-9):
                    nodes[k, 0], nodes[k, 1] = x, y
                    k += 1
    return nodes[:k]


@njit(cache=True)
def route_target(
    position: np.ndarray,
    goal: np.ndarray,
    walls: np.ndarray,
    near: np.ndarray,
    offset: float,
    clearance: float,
    engage: float,
) -> tuple[float, float, float]:
    """Where one robot steers, and the length of its route to the goal.

    The goal itself when the segment to it keeps ``clearance`` from the walls (or, for a robot
    already nearer a wall, no less than it is now), or when the robot is farther than
    ``offset + engage`` from every wall. Otherwise the first node of the shortest
    route (Dijkstra over nodes joined by segments with ``clearance``), reached from the nodes in
    view with that clearance, else from those merely in line of sight; the goal when no route
    exists.

    Returns:
        ``(x, y, route_length_m)``.
    """
    start_clear = segment_wall_distance(position, position, walls, near)
    need = min(clearance, start_clear) - 1e-9
    direct = math.hypot(goal[0] - position[0], goal[1] - position[1])
    in_view = segment_wall_distance(position, goal, walls, near) >= need
    if in_view or start_clear > offset + engage:
        return goal[0], goal[1], direct
    nodes = route_nodes(walls, near, offset)
    k = nodes.shape[0]
    to_goal = np.full(k, np.inf)
    for a in range(k):
        if segment_wall_distance(nodes[a], goal, walls, near) >= clearance:
            to_goal[a] = math.hypot(goal[0] - nodes[a, 0], goal[1] - nodes[a, 1])
    done = np.zeros(k, dtype=np.bool_)
    for _ in range(k):
        a, best = -1, np.inf
        for b in range(k):
            if not done[b] and to_goal[b] < best:
                a, best = b, to_goal[b]
        if a < 0:
            break
        done[a] = True
        for b in range(k):
            if done[b]:
                continue
            step = math.hypot(nodes[a, 0] - nodes[b, 0], nodes[a, 1] - nodes[b, 1])
            if (
                best + step < to_goal[b]
                and segment_wall_distance(nodes[a], nodes[b], walls, near) >= clearance
            ):
                to_goal[b] = best + step
    for tier_need in (need, LINE_OF_SIGHT_M):
        target, length = -1, np.inf
        for a in range(k):
            if not np.isfinite(to_goal[a]):
                continue
            total = math.hypot(nodes[a, 0] - position[0], nodes[a, 1] - position[1]) + to_goal[a]
            if (
                total < length
                and segment_wall_distance(position, nodes[a], walls, near) >= tier_need
            ):
                target, length = a, total
        if target >= 0:
            return nodes[target, 0], nodes[target, 1], length
    return goal[0], goal[1], direct


@njit(cache=True)
def route_targets(
    positions: np.ndarray,
    goals: np.ndarray,
    walls: np.ndarray,
    near: np.ndarray,
    offsets: np.ndarray,
    clearances: np.ndarray,
    engage: float,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`route_target` for every robot: ``(targets (n, 2), route_lengths (n,))``.

    Args:
        positions: ``(n, 2)``.
        goals: ``(n, 2)``.
        walls: ``(W, 4)`` the known wall map.
        near: ``(n, W)`` bool, the walls each robot knows of.
        offsets: ``(n,)`` node distance beyond the wall ends (each robot's ORCA radius).
        clearances: ``(n,)`` wall distance a segment in view keeps (each robot's radius).
        engage: Routing starts within ``offsets + engage`` of a wall.
    """
    n = positions.shape[0]
    targets = np.empty((n, 2))
    lengths = np.empty(n)
    for i in range(n):
        x, y, length = route_target(
            positions[i], goals[i], walls, near[i], offsets[i], clearances[i], engage
        )
        targets[i, 0], targets[i, 1], lengths[i] = x, y, length
    return targets, lengths
