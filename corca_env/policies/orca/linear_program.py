"""The three small linear programs that pick ORCA's new velocity (RVO2's ``linearProgram1/2/3``).

Lines are rows ``(point_x, point_y, direction_x, direction_y)``; line ``i`` permits the
velocities ``v`` with ``det(direction_i, point_i - v) <= 0`` (left of the directed line). All
programs also keep ``|v| <= radius`` (the speed disc). They are incremental (Seidel-style):
lines are added one by one and the optimum is only recomputed, on the new line, when it breaks
that line. Results are returned as ``(x, y)`` tuples so the numba kernels never allocate.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from corca_env.policies.orca.lines import RVO_EPSILON, det


@njit(cache=True)
def linear_program1(
    lines: np.ndarray,
    line_no: int,
    radius: float,
    opt_x: float,
    opt_y: float,
    direction_opt: bool,
) -> tuple[bool, float, float]:
    """Best velocity on line ``line_no`` subject to lines ``0 .. line_no-1`` and the speed disc.

    Follows RVO2's ``linearProgram1``. Points on the line are ``point + t * direction``; the
    disc clips ``t`` to ``[t_left, t_right]`` and every earlier line clips one end (or, when
    parallel to it, either leaves the line whole or rules it out). With ``direction_opt`` the
    end furthest along the unit vector ``opt`` is taken, otherwise the point nearest to ``opt``.

    Returns:
        ``(feasible, x, y)``; ``x, y`` are meaningful only when feasible.
    """
    px = lines[line_no, 0]
    py = lines[line_no, 1]
    dx = lines[line_no, 2]
    dy = lines[line_no, 3]
    dot = px * dx + py * dy
    disc = dot * dot + radius * radius - (px * px + py * py)
    if disc < 0.0:
        # The speed disc misses the line entirely.
        return False, 0.0, 0.0
    root = np.sqrt(disc)
    t_left = -dot - root
    t_right = -dot + root
    for i in range(line_no):
        denominator = det(dx, dy, lines[i, 2], lines[i, 3])
        numerator = det(lines[i, 2], lines[i, 3], px - lines[i, 0], py - lines[i, 1])
        if abs(denominator) <= RVO_EPSILON:
            # (Almost) parallel: line i keeps all of this line or none of it.
            if numerator < 0.0:
                return False, 0.0, 0.0
            continue
        t = numerator / denominator
        if denominator >= 0.0:
            t_right = min(t_right, t)
        else:
            t_left = max(t_left, t)
        if t_left > t_right:
            return False, 0.0, 0.0
    if direction_opt:
        t = t_right if opt_x * dx + opt_y * dy > 0.0 else t_left
    else:
        t = dx * (opt_x - px) + dy * (opt_y - py)
        t = min(max(t, t_left), t_right)
    return True, px + t * dx, py + t * dy


@njit(cache=True)
def linear_program2(
    lines: np.ndarray,
    radius: float,
    opt_x: float,
    opt_y: float,
    direction_opt: bool,
) -> tuple[int, float, float]:
    """Velocity nearest to ``opt`` (or furthest along it) satisfying every line and the disc.

    Follows RVO2's ``linearProgram2``: start from the unconstrained optimum (clipped to the
    disc), then for each line the current result breaks, re-optimize on that line with
    :func:`linear_program1`.

    Returns:
        ``(fail, x, y)``: ``fail == len(lines)`` on success; otherwise the index of the first
        line that made the program infeasible, with ``x, y`` the result before that line.
    """
    if direction_opt:
        # opt is a unit vector here.
        rx = opt_x * radius
        ry = opt_y * radius
    elif opt_x * opt_x + opt_y * opt_y > radius * radius:
        norm = np.sqrt(opt_x * opt_x + opt_y * opt_y)
        rx = opt_x / norm * radius
        ry = opt_y / norm * radius
    else:
        rx = opt_x
        ry = opt_y
    for i in range(lines.shape[0]):
        if det(lines[i, 2], lines[i, 3], lines[i, 0] - rx, lines[i, 1] - ry) > 0.0:
            ok, x, y = linear_program1(lines, i, radius, opt_x, opt_y, direction_opt)
            if not ok:
                return i, rx, ry
            rx = x
            ry = y
    return lines.shape[0], rx, ry


@njit(cache=True)
def linear_program3(
    lines: np.ndarray,
    num_obst_lines: int,
    begin_line: int,
    radius: float,
    result_x: float,
    result_y: float,
) -> tuple[float, float]:
    """Velocity that minimizes the largest violation of the agent lines, obstacle lines hard.

    Follows RVO2's ``linearProgram3``, used when :func:`linear_program2` fails at
    ``begin_line``. The first ``num_obst_lines`` lines (obstacles) stay hard constraints. For
    each later line broken by more than the current worst violation ``d``, the velocities that
    violate line ``i`` no more than each earlier agent line ``j`` are bounded by the bisector
    of ``i`` and ``j``; the point furthest into line ``i`` (direction of its normal) within
    those bisectors, the obstacle lines and the disc is the new optimum (a 2-D LP solved by
    :func:`linear_program2` with direction optimization).

    Args:
        lines: All lines, obstacle lines first.
        num_obst_lines: How many leading lines are obstacle lines.
        begin_line: The line at which :func:`linear_program2` failed.
        radius: Speed limit.
        result_x: Result of :func:`linear_program2` before it failed (x).
        result_y: Same, y.

    Returns:
        The new velocity ``(x, y)``.
    """
    n = lines.shape[0]
    proj = np.empty((n, 4))
    distance = 0.0
    rx = result_x
    ry = result_y
    for i in range(begin_line, n):
        pix = lines[i, 0]
        piy = lines[i, 1]
        dix = lines[i, 2]
        diy = lines[i, 3]
        if det(dix, diy, pix - rx, piy - ry) <= distance:
            continue
        proj[:num_obst_lines] = lines[:num_obst_lines]
        count = num_obst_lines
        for j in range(num_obst_lines, i):
            djx = lines[j, 2]
            djy = lines[j, 3]
            determinant = det(dix, diy, djx, djy)
            if abs(determinant) <= RVO_EPSILON:
                if dix * djx + diy * djy > 0.0:
                    # Same direction: line j is never the worse of the two; no bound.
                    continue
                # Opposite directions: the bisector runs midway between the lines.
                qx = 0.5 * (pix + lines[j, 0])
                qy = 0.5 * (piy + lines[j, 1])
            else:
                s = det(djx, djy, pix - lines[j, 0], piy - lines[j, 1]) / determinant
                qx = pix + s * dix
                qy = piy + s * diy
            bx = djx - dix
            by = djy - diy
            norm = np.sqrt(bx * bx + by * by)
            proj[count, 0] = qx
            proj[count, 1] = qy
            proj[count, 2] = bx / norm
            proj[count, 3] = by / norm
            count += 1
        fail, x, y = linear_program2(proj[:count], radius, -diy, dix, True)
        if fail >= count:
            rx = x
            ry = y
        # Otherwise a rounding failure: keep the previous result, as RVO2 does.
        distance = det(dix, diy, pix - rx, piy - ry)
    return rx, ry
