"""Vectorized 2-D geometry: rotations, point-segment distances and the compiled ray caster."""

from __future__ import annotations

import numba
import numpy as np


def rotate(vectors: np.ndarray, angles: np.ndarray | float) -> np.ndarray:
    """Rotate ``(..., 2)`` vectors CCW by ``angles`` (broadcast over the leading axes)."""
    c, s = np.cos(angles), np.sin(angles)
    x, y = vectors[..., 0], vectors[..., 1]
    return np.stack((c * x - s * y, s * x + c * y), axis=-1)


def point_segment_distance(points: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """Distances between every point ``(P, 2)`` and every segment ``(S, 2, 2)``, shape ``(P, S)``."""
    a = segments[None, :, 0, :]
    ab = segments[None, :, 1, :] - a
    ap = points[:, None, :] - a
    length_sq = np.maximum(np.einsum("psk,psk->ps", ab, ab), 1e-300)
    t = np.clip(np.einsum("psk,psk->ps", ap, ab) / length_sq, 0.0, 1.0)
    closest = a + t[..., None] * ab
    return np.asarray(np.linalg.norm(points[:, None, :] - closest, axis=-1))


def segments_intersect(p: np.ndarray, q: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """Whether each segment ``p[i]-q[i]`` crosses any of ``segments`` ``(S, 2, 2)``; shape ``(P,)``."""
    if len(segments) == 0:
        return np.zeros(len(p), dtype=bool)
    a, b = segments[None, :, 0, :], segments[None, :, 1, :]
    p, q = p[:, None, :], q[:, None, :]

    def cross(o: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        return np.asarray(
            (u[..., 0] - o[..., 0]) * (v[..., 1] - o[..., 1])
            - (u[..., 1] - o[..., 1]) * (v[..., 0] - o[..., 0])
        )

    d1, d2 = cross(a, b, p), cross(a, b, q)
    d3, d4 = cross(p, q, a), cross(p, q, b)
    hit = (d1 * d2 < 0) & (d3 * d4 < 0)
    return np.asarray(hit.any(axis=1))


@numba.njit(cache=True, fastmath=False)
def cast_rays(
    origins: np.ndarray,
    directions: np.ndarray,
    ray_owner: np.ndarray,
    segments: np.ndarray,
    segment_owner: np.ndarray,
    max_range: float,
) -> np.ndarray:
    """Distance along each ray to the first segment it hits, or ``max_range``.

    Args:
        origins: Ray starts, ``(R, 2)``.
        directions: Unit ray directions, ``(R, 2)``.
        ray_owner: Robot index of each ray, ``(R,)``; segments of the same owner are ignored, so
            a robot never sees itself.
        segments: Segments as ``(S, 4)`` rows ``(ax, ay, bx, by)``.
        segment_owner: Robot index of each segment, or -1 for walls, ``(S,)``.
        max_range: Cut-off; rays that hit nothing within it return exactly this value.
    """
    n_rays = origins.shape[0]
    out = np.full(n_rays, max_range)
    for r in range(n_rays):
        ox, oy = origins[r, 0], origins[r, 1]
        dx, dy = directions[r, 0], directions[r, 1]
        owner = ray_owner[r]
        best = max_range
        for s in range(segments.shape[0]):
            if segment_owner[s] == owner:
                continue
            ax, ay = segments[s, 0], segments[s, 1]
            ex, ey = segments[s, 2] - ax, segments[s, 3] - ay
            denom = dx * ey - dy * ex
            if denom == 0.0:
                continue
            wx, wy = ax - ox, ay - oy
            t = (wx * ey - wy * ex) / denom
            if t < 0.0 or t >= best:
                continue
            u = (wx * dy - wy * dx) / denom
            if 0.0 <= u <= 1.0:
                best = t
        out[r] = best
    return out
