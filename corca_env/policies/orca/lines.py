"""ORCA half-planes ("lines") of one agent: neighbour selection, obstacle lines, agent lines.

A line is a row ``(point_x, point_y, direction_x, direction_y)`` with a unit direction; the
permitted half-plane of velocities lies to its left: ``det(direction, v - point) >= 0``.
The maths follows van den Berg et al., "Reciprocal n-body collision avoidance" (ISRR 2011), in
the form RVO2's ``Agent::computeNeighbors`` / ``Agent::computeNewVelocity`` build it; it is
re-derived and written here in float64 numba kernels.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

RVO_EPSILON = 1e-5
"""Tolerance RVO2 uses for "parallel" and "already covered" tests."""


@dataclass(frozen=True, eq=False)
class ObstacleSet:
    """Static obstacles as RVO2's vertex rings, preprocessed once (``RVOSimulator::addObstacle``).

    Each vertex starts one directed edge to its successor; a polygon's vertices are listed
    counter-clockwise, and a 2-vertex obstacle is a wall segment (two opposite edges, both
    vertices convex). Agents only see an edge from its right-hand side (outside a CCW polygon).

    Attributes:
        vertices: Shape ``(V, 4)``: vertex ``x, y`` and unit direction ``dx, dy`` to the next one.
        links: Shape ``(V, 3)``, int64: index of the next vertex, previous vertex, and 1 when the
            vertex is convex (left turn or straight), else 0.
    """

    vertices: np.ndarray
    links: np.ndarray

    @classmethod
    def from_polygons(cls, polygons: Sequence[ArrayLike]) -> ObstacleSet:
        """Build the rings from ``(m, 2)`` vertex arrays (``m >= 2``, CCW polygons or segments).

        Raises:
            ValueError: If an array is not ``(m, 2)`` with ``m >= 2`` finite values or has a
                zero-length edge.
        """
        rows: list[np.ndarray] = []
        links: list[np.ndarray] = []
        start = 0
        for k, polygon in enumerate(polygons):
            pts = np.asarray(polygon, dtype=np.float64)
            if pts.ndim != 2 or pts.shape[1] != 2 or pts.shape[0] < 2:
                raise ValueError(f"obstacle {k}: expected shape (m >= 2, 2), got {pts.shape}")
            if not np.isfinite(pts).all():
                raise ValueError(f"obstacle {k}: vertices must be finite")
            m = pts.shape[0]
            nxt = np.roll(pts, -1, axis=0)
            edges = nxt - pts
            lengths = np.hypot(edges[:, 0], edges[:, 1])
            if (lengths == 0).any():
                raise ValueError(f"obstacle {k}: zero-length edge")
            # Convex vertex: the path prev -> vertex -> next turns left (or goes straight).
            prev_pts = np.roll(pts, 1, axis=0)
            a = pts - prev_pts
            b = nxt - prev_pts
            turn = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
            convex = np.ones(m, dtype=np.int64) if m == 2 else (turn >= 0).astype(np.int64)
            index = np.arange(m)
            rows.append(np.column_stack([pts, edges / lengths[:, None]]))
            links.append(
                np.column_stack([start + (index + 1) % m, start + (index - 1) % m, convex])
            )
            start += m
        if not rows:
            return cls(np.zeros((0, 4)), np.zeros((0, 3), dtype=np.int64))
        return cls(np.ascontiguousarray(np.vstack(rows)), np.ascontiguousarray(np.vstack(links)))

    @classmethod
    def from_segments(cls, segments: ArrayLike) -> ObstacleSet:
        """Build from wall segments, shape ``(m, 2, 2)``; same as 2-vertex polygons, vectorized.

        Raises:
            ValueError: On a wrong shape, non-finite values or a zero-length segment.
        """
        seg = np.asarray(segments, dtype=np.float64)
        if seg.size == 0:
            return cls(np.zeros((0, 4)), np.zeros((0, 3), dtype=np.int64))
        if seg.ndim != 3 or seg.shape[1:] != (2, 2):
            raise ValueError(f"segments: expected shape (m, 2, 2), got {seg.shape}")
        if not np.isfinite(seg).all():
            raise ValueError("segments: endpoints must be finite")
        edge = seg[:, 1] - seg[:, 0]
        length = np.hypot(edge[:, 0], edge[:, 1])
        if (length == 0).any():
            raise ValueError("segments: zero-length segment")
        unit = edge / length[:, None]
        m = seg.shape[0]
        vertices = np.empty((2 * m, 4))
        vertices[0::2, :2] = seg[:, 0]
        vertices[1::2, :2] = seg[:, 1]
        vertices[0::2, 2:] = unit
        vertices[1::2, 2:] = -unit
        other = np.arange(2 * m) ^ 1
        links = np.column_stack([other, other, np.ones(2 * m, dtype=np.int64)])
        return cls(vertices, np.ascontiguousarray(links, dtype=np.int64))


class WallCache:
    """A robot's known walls as an :class:`ObstacleSet`, rebuilt only when the walls change."""

    def __init__(self) -> None:
        self._walls: np.ndarray | None = None
        self._obstacles = ObstacleSet.from_segments(np.zeros((0, 2, 2)))

    def clear(self) -> None:
        """Forget the walls (a new episode may have others)."""
        self._walls = None

    def get(self, walls: np.ndarray) -> ObstacleSet:
        """The obstacle set of ``walls`` (``(m, 2, 2)`` segments)."""
        if self._walls is None or not (walls is self._walls or np.array_equal(walls, self._walls)):
            self._obstacles = ObstacleSet.from_segments(walls)
        self._walls = walls
        return self._obstacles


@njit(cache=True)
def det(ax: float, ay: float, bx: float, by: float) -> float:
    """2-D cross product ``a x b`` (positive when ``b`` turns left from ``a``)."""
    return ax * by - ay * bx


@njit(cache=True)
def select_agent_neighbors(
    px: float,
    py: float,
    neighbors: np.ndarray,
    neighbor_dist: float,
    max_neighbors: int,
    order: np.ndarray,
    dist_sq: np.ndarray,
) -> int:
    """The ``max_neighbors`` nearest rows closer than ``neighbor_dist`` (``insertAgentNeighbor``).

    Rows are inserted in order into a list kept sorted by squared distance; once the list is
    full the search range shrinks to its farthest entry, exactly as RVO2 does.

    Returns:
        The count ``n``; ``order[:n]`` holds row indices nearest first, ``dist_sq[:n]`` their
        squared distances.
    """
    if max_neighbors <= 0:
        return 0
    range_sq = neighbor_dist * neighbor_dist
    count = 0
    for j in range(neighbors.shape[0]):
        dx = px - neighbors[j, 0]
        dy = py - neighbors[j, 1]
        d = dx * dx + dy * dy
        if d < range_sq:
            if count < max_neighbors:
                count += 1
            i = count - 1
            while i > 0 and d < dist_sq[i - 1]:
                dist_sq[i] = dist_sq[i - 1]
                order[i] = order[i - 1]
                i -= 1
            dist_sq[i] = d
            order[i] = j
            if count == max_neighbors:
                range_sq = dist_sq[count - 1]
    return count


@njit(cache=True)
def select_obstacle_neighbors(
    px: float,
    py: float,
    vertices: np.ndarray,
    links: np.ndarray,
    range_sq: float,
    order: np.ndarray,
    dist_sq: np.ndarray,
) -> int:
    """Edges seen from their right side within ``sqrt(range_sq)``, nearest first.

    Follows RVO2's ``KdTree::queryObstacleTreeRecursive`` + ``Agent::insertObstacleNeighbor``
    (stable insertion by squared distance to the segment; ties keep vertex order, which is the
    tree's visiting order for one convex obstacle).

    Returns:
        The count ``n``; ``order[:n]`` holds first-vertex indices of the edges.
    """
    count = 0
    for e in range(vertices.shape[0]):
        ax = vertices[e, 0]
        ay = vertices[e, 1]
        nxt = links[e, 0]
        ex = vertices[nxt, 0] - ax
        ey = vertices[nxt, 1] - ay
        left_of = det(ax - px, ay - py, ex, ey)
        len_sq = ex * ex + ey * ey
        if left_of >= 0.0 or left_of * left_of / len_sq >= range_sq:
            continue
        r = ((px - ax) * ex + (py - ay) * ey) / len_sq
        if r < 0.0:
            dx = px - ax
            dy = py - ay
        elif r > 1.0:
            dx = px - vertices[nxt, 0]
            dy = py - vertices[nxt, 1]
        else:
            dx = px - (ax + r * ex)
            dy = py - (ay + r * ey)
        d = dx * dx + dy * dy
        if d < range_sq:
            i = count
            count += 1
            while i > 0 and d < dist_sq[i - 1]:
                dist_sq[i] = dist_sq[i - 1]
                order[i] = order[i - 1]
                i -= 1
            dist_sq[i] = d
            order[i] = e
    return count


@njit(cache=True)
def _unit_or_towards_origin(wx: float, wy: float, cx: float, cy: float) -> tuple[float, float]:
    """Unit vector of ``w``; for ``w = 0`` (velocity at a cut-off centre ``c``), that of ``-c``."""
    w = np.sqrt(wx * wx + wy * wy)
    if w > 0.0:
        return wx / w, wy / w
    c = np.sqrt(cx * cx + cy * cy)
    return -cx / c, -cy / c


@njit(cache=True)
def _push(lines: np.ndarray, n: int, px: float, py: float, dx: float, dy: float) -> int:
    lines[n, 0] = px
    lines[n, 1] = py
    lines[n, 2] = dx
    lines[n, 3] = dy
    return n + 1


@njit(cache=True)
def add_obstacle_lines(
    px: float,
    py: float,
    vx: float,
    vy: float,
    radius: float,
    time_horizon_obst: float,
    vertices: np.ndarray,
    links: np.ndarray,
    edges: np.ndarray,
    lines: np.ndarray,
) -> int:
    """Write one line per obstacle edge in ``edges`` (nearest first) into ``lines``.

    The truncated velocity obstacle of an edge is the set of velocities that reach the edge,
    inflated by ``radius``, within ``time_horizon_obst``: a cut-off segment between two scaled
    discs (``vertex / tau``, radius ``radius / tau``) bounded by two legs tangent to the
    vertices' discs. The current velocity is projected on its nearest boundary part and the
    boundary's tangent becomes the line (obstacles do not move, so no half-sharing). Already
    colliding edges give a line through the origin; edges whose VO lies behind earlier lines
    are skipped; a leg that would point into the neighbouring edge at a convex vertex is
    replaced by that edge ("foreign" leg, no line when projected on). Follows the obstacle part
    of RVO2's ``Agent::computeNewVelocity``; where RVO2 would normalize a zero vector (NaN) the
    direction towards the origin is used, and a centre exactly on a vertex adds no line.

    Returns:
        The number of lines written.
    """
    inv_tau = 1.0 / time_horizon_obst
    r_sq = radius * radius
    n = 0
    for k in range(edges.shape[0]):
        o1 = edges[k]
        o2 = links[o1, 0]
        r1x = vertices[o1, 0] - px
        r1y = vertices[o1, 1] - py
        r2x = vertices[o2, 0] - px
        r2y = vertices[o2, 1] - py

        covered = False
        for j in range(n):
            c1 = det(
                inv_tau * r1x - lines[j, 0], inv_tau * r1y - lines[j, 1], lines[j, 2], lines[j, 3]
            )
            c2 = det(
                inv_tau * r2x - lines[j, 0], inv_tau * r2y - lines[j, 1], lines[j, 2], lines[j, 3]
            )
            if c1 - inv_tau * radius >= -RVO_EPSILON and c2 - inv_tau * radius >= -RVO_EPSILON:
                covered = True
                break
        if covered:
            continue

        d1 = r1x * r1x + r1y * r1y
        d2 = r2x * r2x + r2y * r2y
        ox = vertices[o2, 0] - vertices[o1, 0]
        oy = vertices[o2, 1] - vertices[o1, 1]
        s = (-r1x * ox - r1y * oy) / (ox * ox + oy * oy)
        qx = -r1x - s * ox
        qy = -r1y - s * oy
        d_line = qx * qx + qy * qy
        convex1 = links[o1, 2] == 1
        convex2 = links[o2, 2] == 1

        # Already colliding: the constraint passes through the origin (move straight out); a
        # centre exactly on the vertex has no "out" direction and gets no line.
        if s < 0.0 and d1 <= r_sq:
            if convex1 and d1 > 0.0:
                norm = np.sqrt(d1)
                n = _push(lines, n, 0.0, 0.0, -r1y / norm, r1x / norm)
            continue
        if s > 1.0 and d2 <= r_sq:
            if convex2 and d2 > 0.0 and det(r2x, r2y, vertices[o2, 2], vertices[o2, 3]) >= 0.0:
                norm = np.sqrt(d2)
                n = _push(lines, n, 0.0, 0.0, -r2y / norm, r2x / norm)
            continue
        if 0.0 <= s <= 1.0 and d_line <= r_sq:
            n = _push(lines, n, 0.0, 0.0, -vertices[o1, 2], -vertices[o1, 3])
            continue

        # Legs: tangents from the origin to the inflated vertex discs.
        if s < 0.0 and d_line <= r_sq:
            # Seen obliquely: the first vertex alone defines the velocity obstacle.
            if not convex1:
                continue
            o2 = o1
            convex2 = convex1
            leg = np.sqrt(d1 - r_sq)
            llx = (r1x * leg - r1y * radius) / d1
            lly = (r1x * radius + r1y * leg) / d1
            rlx = (r1x * leg + r1y * radius) / d1
            rly = (-r1x * radius + r1y * leg) / d1
        elif s > 1.0 and d_line <= r_sq:
            # Seen obliquely: the second vertex alone defines the velocity obstacle.
            if not convex2:
                continue
            o1 = o2
            convex1 = convex2
            leg = np.sqrt(d2 - r_sq)
            llx = (r2x * leg - r2y * radius) / d2
            lly = (r2x * radius + r2y * leg) / d2
            rlx = (r2x * leg + r2y * radius) / d2
            rly = (-r2x * radius + r2y * leg) / d2
        else:
            if convex1:
                leg = np.sqrt(d1 - r_sq)
                llx = (r1x * leg - r1y * radius) / d1
                lly = (r1x * radius + r1y * leg) / d1
            else:
                # Non-convex vertex: the left leg continues the cut-off line.
                llx = -vertices[o1, 2]
                lly = -vertices[o1, 3]
            if convex2:
                leg = np.sqrt(d2 - r_sq)
                rlx = (r2x * leg + r2y * radius) / d2
                rly = (-r2x * radius + r2y * leg) / d2
            else:
                rlx = vertices[o1, 2]
                rly = vertices[o1, 3]

        # At a convex vertex a leg may not point into the adjacent edge: use that edge instead.
        left_neighbor = links[o1, 1]
        left_foreign = False
        right_foreign = False
        if (
            convex1
            and det(llx, lly, -vertices[left_neighbor, 2], -vertices[left_neighbor, 3]) >= 0.0
        ):
            llx = -vertices[left_neighbor, 2]
            lly = -vertices[left_neighbor, 3]
            left_foreign = True
        if convex2 and det(rlx, rly, vertices[o2, 2], vertices[o2, 3]) <= 0.0:
            rlx = vertices[o2, 2]
            rly = vertices[o2, 3]
            right_foreign = True

        # Cut-off centres: the vertices scaled by 1 / tau.
        lcx = inv_tau * (vertices[o1, 0] - px)
        lcy = inv_tau * (vertices[o1, 1] - py)
        rcx = inv_tau * (vertices[o2, 0] - px)
        rcy = inv_tau * (vertices[o2, 1] - py)
        cvx = rcx - lcx
        cvy = rcy - lcy
        single = o1 == o2
        wlx = vx - lcx
        wly = vy - lcy
        wrx = vx - rcx
        wry = vy - rcy
        t = 0.5 if single else (wlx * cvx + wly * cvy) / (cvx * cvx + cvy * cvy)
        t_left = wlx * llx + wly * lly
        t_right = wrx * rlx + wry * rly

        if (t < 0.0 and t_left < 0.0) or (single and t_left < 0.0 and t_right < 0.0):
            # Nearest boundary: the left cut-off disc.
            ux, uy = _unit_or_towards_origin(wlx, wly, lcx, lcy)
            n = _push(lines, n, lcx + radius * inv_tau * ux, lcy + radius * inv_tau * uy, uy, -ux)
            continue
        if t > 1.0 and t_right < 0.0:
            # Nearest boundary: the right cut-off disc.
            ux, uy = _unit_or_towards_origin(wrx, wry, rcx, rcy)
            n = _push(lines, n, rcx + radius * inv_tau * ux, rcy + radius * inv_tau * uy, uy, -ux)
            continue

        dist_cutoff = np.inf
        if not (t < 0.0 or t > 1.0 or single):
            ex = wlx - t * cvx
            ey = wly - t * cvy
            dist_cutoff = ex * ex + ey * ey
        dist_left = np.inf
        if t_left >= 0.0:
            ex = wlx - t_left * llx
            ey = wly - t_left * lly
            dist_left = ex * ex + ey * ey
        dist_right = np.inf
        if t_right >= 0.0:
            ex = wrx - t_right * rlx
            ey = wry - t_right * rly
            dist_right = ex * ex + ey * ey

        if dist_cutoff <= dist_left and dist_cutoff <= dist_right:
            dx = -vertices[o1, 2]
            dy = -vertices[o1, 3]
            n = _push(lines, n, lcx - radius * inv_tau * dy, lcy + radius * inv_tau * dx, dx, dy)
        elif dist_left <= dist_right:
            if not left_foreign:
                n = _push(
                    lines, n, lcx - radius * inv_tau * lly, lcy + radius * inv_tau * llx, llx, lly
                )
        elif not right_foreign:
            dx = -rlx
            dy = -rly
            n = _push(lines, n, rcx - radius * inv_tau * dy, rcy + radius * inv_tau * dx, dx, dy)
    return n


@njit(cache=True)
def add_agent_lines(
    px: float,
    py: float,
    vx: float,
    vy: float,
    radius: float,
    time_horizon: float,
    time_step: float,
    neighbors: np.ndarray,
    responsibility: np.ndarray,
    chosen: np.ndarray,
    lines: np.ndarray,
    n: int,
) -> int:
    """Append one reciprocal line per chosen neighbour row ``(px, py, vx, vy, r)`` after row ``n``.

    ``responsibility[j]`` is the share of the avoidance this agent takes for neighbour row ``j``
    (RVO2: 0.5, each agent half); C-ORCA raises it per pair to make one robot yield.

    The velocity obstacle of a neighbour is the set of relative velocities that bring the two
    discs into contact within ``time_horizon``: a cone from the origin tangent to the disc
    ``(p_rel, r_a + r_b)`` truncated by the disc ``(p_rel / tau, (r_a + r_b) / tau)``. ``u`` is
    the smallest change of the relative velocity that leaves it; each agent takes its share of
    it (half, in RVO2), so the line passes through ``v + share * u`` along the nearest
    boundary's tangent. When the
    discs already overlap, the cut-off disc of one ``time_step`` is used instead, which asks to
    separate within the next step. Follows the agent part of RVO2's
    ``Agent::computeNewVelocity``. Where RVO2 would normalize a zero vector (NaN) the direction
    towards the origin is used, and a neighbour exactly on the agent with the same velocity
    adds no line.

    Returns:
        The new line count.
    """
    inv_tau = 1.0 / time_horizon
    for k in range(chosen.shape[0]):
        j = chosen[k]
        rpx = neighbors[j, 0] - px
        rpy = neighbors[j, 1] - py
        rvx = vx - neighbors[j, 2]
        rvy = vy - neighbors[j, 3]
        dist_sq = rpx * rpx + rpy * rpy
        comb = radius + neighbors[j, 4]
        comb_sq = comb * comb
        if dist_sq > comb_sq:
            wx = rvx - inv_tau * rpx
            wy = rvy - inv_tau * rpy
            w_sq = wx * wx + wy * wy
            dot = wx * rpx + wy * rpy
            if dot < 0.0 and dot * dot > comb_sq * w_sq:
                # Nearest boundary: the cut-off disc.
                w = np.sqrt(w_sq)
                ux = wx / w
                uy = wy / w
                dx = uy
                dy = -ux
                scale = comb * inv_tau - w
                du_x = scale * ux
                du_y = scale * uy
            else:
                # Nearest boundary: a leg of the cone.
                leg = np.sqrt(dist_sq - comb_sq)
                if det(rpx, rpy, wx, wy) > 0.0:
                    dx = (rpx * leg - rpy * comb) / dist_sq
                    dy = (rpx * comb + rpy * leg) / dist_sq
                else:
                    dx = -(rpx * leg + rpy * comb) / dist_sq
                    dy = -(-rpx * comb + rpy * leg) / dist_sq
                proj = rvx * dx + rvy * dy
                du_x = proj * dx - rvx
                du_y = proj * dy - rvy
        else:
            inv_dt = 1.0 / time_step
            wx = rvx - inv_dt * rpx
            wy = rvy - inv_dt * rpy
            if wx == 0.0 and wy == 0.0 and dist_sq == 0.0:
                continue
            ux, uy = _unit_or_towards_origin(wx, wy, inv_dt * rpx, inv_dt * rpy)
            w = np.sqrt(wx * wx + wy * wy)
            dx = uy
            dy = -ux
            scale = comb * inv_dt - w
            du_x = scale * ux
            du_y = scale * uy
        share = responsibility[j]
        n = _push(lines, n, vx + share * du_x, vy + share * du_y, dx, dy)
    return n
