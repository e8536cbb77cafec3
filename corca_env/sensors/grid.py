"""Uniform-grid neighbour search: for every robot, the others within a cut-off distance.

Sonar and perception both start from these candidate lists, so their cost per robot stays
nearly flat as the crowd grows (each robot looks at the 3 x 3 cells around it, not at all N).
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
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
