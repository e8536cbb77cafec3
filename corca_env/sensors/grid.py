"""Neighbour search: for every robot, the others within a cut-off distance.

Sonar and perception both start from these candidate lists. In crowds beyond
:data:`SMALL_CROWD` a uniform grid keeps the cost per robot nearly flat as the crowd grows (each
robot looks at the 3 x 3 cells around it, not at all N); in smaller ones every pair is tested
straight into preallocated arrays, which costs less than building the grid. Both give the same
lists, distances and order.
"""

from __future__ import annotations

import numba
import numpy as np

SMALL_CROWD = 64
"""Crowds up to this size test all pairs; larger ones use the grid."""


def near_pairs(
    positions: np.ndarray, visible: np.ndarray, cutoff: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every visible robot's visible neighbours within ``cutoff``, in CSR form.

    Args:
        positions: ``(N, 2)`` robot centres.
        visible: ``(N,)`` robots that take part; the others have no neighbours and are no one's.
        cutoff: Largest centre distance kept, metres.

    Returns:
        ``(offsets, indices, distances)``: robot ``i``'s neighbours are
        ``indices[offsets[i]:offsets[i + 1]]`` (ascending index) at ``distances[...]``.
    """
    n = len(positions)
    if n > SMALL_CROWD:
        return _grid_pairs(positions, visible, cutoff)
    offsets = np.empty(n + 1, dtype=np.int64)
    indices = np.empty(n * n, dtype=np.int64)
    distances = np.empty(n * n)
    _all_pairs(positions, visible, cutoff, offsets, (indices, distances))
    used = int(offsets[n])
    return offsets, indices[:used], distances[:used]


@numba.njit(cache=True)
def _all_pairs(
    positions: np.ndarray,
    visible: np.ndarray,
    cutoff: float,
    offsets: np.ndarray,
    out: tuple[np.ndarray, np.ndarray],
) -> None:
    """:func:`near_pairs` by testing every pair, into ``offsets`` and ``out``.

    ``out`` is ``(indices, distances)`` with room for ``N * N``; the distances and their order
    are those of :func:`_grid_pairs`.
    """
    indices, distances = out
    cutoff_sq = cutoff * cutoff
    k = 0
    offsets[0] = 0
    for i in range(positions.shape[0]):
        if visible[i]:
            for j in range(positions.shape[0]):
                if j == i or not visible[j]:
                    continue
                dx = positions[j, 0] - positions[i, 0]
                dy = positions[j, 1] - positions[i, 1]
                d_sq = dx * dx + dy * dy
                if d_sq <= cutoff_sq:
                    indices[k] = j
                    distances[k] = np.sqrt(d_sq)
                    k += 1
        offsets[i + 1] = k


@numba.njit(cache=True)
def _grid_pairs(
    positions: np.ndarray, visible: np.ndarray, cutoff: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`near_pairs` over a uniform grid of ``cutoff`` cells."""
    n = positions.shape[0]
    offsets = np.zeros(n + 1, dtype=np.int64)
    if n == 0:
        return offsets, np.zeros(0, dtype=np.int64), np.zeros(0)
    x0, y0 = positions[:, 0].min(), positions[:, 1].min()
    nx = int((positions[:, 0].max() - x0) / cutoff) + 1
    ny = int((positions[:, 1].max() - y0) / cutoff) + 1
    cell = np.empty(n, dtype=np.int64)
    for i in range(n):
        cell[i] = int((positions[i, 0] - x0) / cutoff) * ny + int((positions[i, 1] - y0) / cutoff)
    order = np.argsort(cell, kind="mergesort")
    first = np.full(nx * ny + 1, n, dtype=np.int64)
    for k in range(n - 1, -1, -1):
        first[cell[order[k]]] = k
    for c in range(nx * ny - 1, -1, -1):
        first[c] = min(first[c], first[c + 1])
    cutoff_sq = cutoff * cutoff
    for sweep in range(2):  # first count, then fill
        if sweep == 1:
            for i in range(n):
                offsets[i + 1] += offsets[i]
            indices = np.empty(offsets[n], dtype=np.int64)
            distances = np.empty(offsets[n])
            fill = offsets[:n].copy()
        for i in range(n):
            if not visible[i]:
                continue
            ci, cj = cell[i] // ny, cell[i] % ny
            for a in range(max(ci - 1, 0), min(ci + 2, nx)):
                for b in range(max(cj - 1, 0), min(cj + 2, ny)):
                    c = a * ny + b
                    for k in range(first[c], first[c + 1]):
                        j = order[k]
                        if j == i or not visible[j]:
                            continue
                        dx = positions[j, 0] - positions[i, 0]
                        dy = positions[j, 1] - positions[i, 1]
                        d_sq = dx * dx + dy * dy
                        if d_sq > cutoff_sq:
                            continue
                        if sweep == 0:
                            offsets[i + 1] += 1
                        else:
                            indices[fill[i]] = j
                            distances[fill[i]] = np.sqrt(d_sq)
                            fill[i] += 1
    for i in range(n):  # ascending neighbour index, independent of the grid's layout
        for k in range(offsets[i] + 1, offsets[i + 1]):
            j, d = indices[k], distances[k]
            m = k
            while m > offsets[i] and indices[m - 1] > j:
                indices[m] = indices[m - 1]
                distances[m] = distances[m - 1]
                m -= 1
            indices[m], distances[m] = j, d
    return offsets, indices, distances
