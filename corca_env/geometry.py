"""2-D geometry: point-segment distances and the compiled ray caster of the sensor rings."""

from __future__ import annotations

import math

import numba
import numpy as np


def point_segment_distance(points: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """Distances between each point ``(P, 2)`` and each segment ``(S, 2, 2)``, shape ``(P, S)``."""
    return np.asarray(
        _point_segment_distance(
            np.ascontiguousarray(points, dtype=np.float64),
            np.ascontiguousarray(segments, dtype=np.float64),
        )
    )


def walls_within(poses: np.ndarray, walls: np.ndarray, range_m: float) -> np.ndarray:
    """``(P, W)`` bool: which wall segments ``(W, 2, 2)`` lie within ``range_m`` of each point.

    ``poses`` rows start with ``(x, y)`` (poses or positions alike): the distances of
    :func:`point_segment_distance`, compared in the same compiled call.
    """
    out = np.empty((len(poses), len(walls)), dtype=bool)
    _walls_within(poses, walls, range_m, out)
    return out


@numba.njit(cache=True)
def _walls_within(poses: np.ndarray, walls: np.ndarray, range_m: float, out: np.ndarray) -> None:
    out[:] = _point_segment_distance(poses, walls) <= range_m


@numba.njit(cache=True)
def point_segment_m(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    """Distance from the point ``(px, py)`` to the segment ``a-b`` (its end if ``a == b``)."""
    ex, ey = bx - ax, by - ay
    wx, wy = px - ax, py - ay
    t = min(max((wx * ex + wy * ey) / max(ex * ex + ey * ey, 1e-300), 0.0), 1.0)
    return math.hypot(wx - t * ex, wy - t * ey)


@numba.njit(cache=True)
def _point_segment_distance(points: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """Compiled body of :func:`point_segment_distance`."""
    out = np.empty((points.shape[0], segments.shape[0]))
    for s in range(segments.shape[0]):
        ax, ay, bx, by = segments[s, 0, 0], segments[s, 0, 1], segments[s, 1, 0], segments[s, 1, 1]
        for p in range(points.shape[0]):
            out[p, s] = point_segment_m(points[p, 0], points[p, 1], ax, ay, bx, by)
    return out


@numba.njit(cache=True)
def ray_segment_hit(
    ox: float, oy: float, dx: float, dy: float, seg: np.ndarray, best: float
) -> float:
    """Distance along the ray to segment ``seg`` ``(ax, ay, bx, by)`` if nearer than ``best``."""
    ax, ay = seg[0], seg[1]
    ex, ey = seg[2] - ax, seg[3] - ay
    denom = dx * ey - dy * ex
    if denom == 0.0:
        return best
    wx, wy = ax - ox, ay - oy
    t = (wx * ey - wy * ex) / denom
    if t < 0.0 or t >= best:
        return best
    u = (wx * dy - wy * dx) / denom
    return t if 0.0 <= u <= 1.0 else best


@numba.njit(cache=True)
def footprint_edges(poses: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """Every robot's footprint edges in the world frame, ``(N, 4, 4)`` rows ``(ax, ay, bx, by)``.

    Args:
        poses: ``(N, 3)`` rows ``(x, y, heading)``.
        corners: ``(4, 2)`` footprint corners in the body frame, in order around the box.
    """
    n = poses.shape[0]
    boxes = np.empty((n, 4, 4))
    for j in range(n):
        c, s = np.cos(poses[j, 2]), np.sin(poses[j, 2])
        for k in range(4):
            m = (k + 1) % 4
            boxes[j, k, 0] = poses[j, 0] + c * corners[k, 0] - s * corners[k, 1]
            boxes[j, k, 1] = poses[j, 1] + s * corners[k, 0] + c * corners[k, 1]
            boxes[j, k, 2] = poses[j, 0] + c * corners[m, 0] - s * corners[m, 1]
            boxes[j, k, 3] = poses[j, 1] + s * corners[m, 0] + c * corners[m, 1]
    return boxes


@numba.njit(cache=True)
def world_ray(
    pose: np.ndarray, c: float, s: float, mount_x: float, mount_y: float, angle: float
) -> tuple[float, float, float, float]:
    """A body-frame ray ``(mount, angle)`` of a robot at ``pose`` in the world frame.

    ``c, s`` are the cosine and sine of the robot's heading, computed once per robot by the
    caller (every ray of the ring shares them).

    Returns:
        ``(ox, oy, dx, dy)``: the origin and the unit direction.
    """
    ox = pose[0] + c * mount_x - s * mount_y
    oy = pose[1] + s * mount_x + c * mount_y
    return ox, oy, np.cos(pose[2] + angle), np.sin(pose[2] + angle)


@numba.njit(cache=True)
def cast_ring(
    poses: np.ndarray,
    offsets: np.ndarray,
    candidates: np.ndarray,
    mounts: np.ndarray,
    angles: np.ndarray,
    walls: np.ndarray,
    corners: np.ndarray,
    reach: float,
    max_range: float,
    out: np.ndarray,
) -> None:
    """Ranges of every ray of every robot's sensor ring to walls and other robots' footprints.

    Robot ``i``'s rays test only the robots ``candidates[offsets[i]:offsets[i + 1]]`` (those
    that can be seen and may lie within range; see :func:`corca_env.sensors.grid.near_pairs`),
    so a robot never sees itself. A candidate is skipped cheaply when its bounding disc (radius
    ``reach``) lies off the ray or beyond the current best hit.

    Args:
        poses: ``(N, 3)`` rows ``(x, y, heading)``.
        offsets: ``(N + 1,)`` CSR offsets into ``candidates``.
        candidates: Robot indices that each robot's rays test.
        mounts: ``(R, 2)`` ray origins in the body frame.
        angles: ``(R,)`` ray directions in the body frame, radians.
        walls: ``(W, 4)`` wall segments ``(ax, ay, bx, by)``.
        corners: ``(4, 2)`` footprint corners in the body frame, in order around the box.
        reach: Radius of the disc about the centre of rotation that covers the footprint.
        max_range: Rays that hit nothing within it read exactly this value.
        out: ``(N, R)``, written: the distances from each ray's origin (passed in: an array
            a kernel returns costs more to hand back than the cast of a quiet step).
    """
    n, rays = poses.shape[0], mounts.shape[0]
    boxes = footprint_edges(poses, corners)
    for i in range(n):
        c, s = np.cos(poses[i, 2]), np.sin(poses[i, 2])
        for r in range(rays):
            ox, oy, dx, dy = world_ray(poses[i], c, s, mounts[r, 0], mounts[r, 1], angles[r])
            best = max_range
            for w in range(walls.shape[0]):
                best = ray_segment_hit(ox, oy, dx, dy, walls[w], best)
            for k in range(offsets[i], offsets[i + 1]):
                j = candidates[k]
                qx, qy = poses[j, 0] - ox, poses[j, 1] - oy
                along = qx * dx + qy * dy
                if along + reach < 0.0 or along - reach >= best:
                    continue
                if abs(qx * dy - qy * dx) > reach:
                    continue
                for e in range(4):
                    best = ray_segment_hit(ox, oy, dx, dy, boxes[j, e], best)
            out[i, r] = best


@numba.njit(cache=True)
def segment_blocked(ax: float, ay: float, bx: float, by: float, walls: np.ndarray) -> bool:
    """Whether the segment a-b properly crosses any wall ``(W, 4)`` (touching does not count)."""
    for w in range(walls.shape[0]):
        px, py, qx, qy = walls[w, 0], walls[w, 1], walls[w, 2], walls[w, 3]
        d1 = (qx - px) * (ay - py) - (qy - py) * (ax - px)
        d2 = (qx - px) * (by - py) - (qy - py) * (bx - px)
        d3 = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
        d4 = (bx - ax) * (qy - ay) - (by - ay) * (qx - ax)
        if d1 * d2 < 0.0 and d3 * d4 < 0.0:
            return True
    return False
