"""Passage priority: a robot coming out of a narrow passage goes first; who waits clears the mouth.

In a doorway one robot at a time can pass, and a robot that comes through meets the crowd that
waits to go the other way right at the mouth: the crowd takes half of every avoidance (ORCA's
reciprocal share) and the robot in the gap the other half, so it inches out while the crowd,
drawn to the gap, closes in on it. The road rule for a narrow place is that traffic already in it
goes first. A *passage* is a gap between a wall end and another wall narrower than two robots
abreast, twice the pair's combined radius (on ``diff`` 2 x (0.558 + 0.488) = 2.09 m), that is
open (its middle is not on a wall: the closed end of a corridor is no passage)
(:func:`passages`). A robot near a passage (the passage's middle closer than the combined
radius) that moves towards this robot, which is not near it itself, has priority: this robot
takes the whole avoidance for it, and while its own way leads at that robot it waits (preferred
velocity zero; ORCA still moves it out of the way). Only robots within ``passage_range_m``
(3 m, how far ahead the rules deal with a meeting) count. No threshold is tuned for the rule;
everything is read from the own observation: the known walls and the perceived neighbours'
positions and velocities.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from corca_env.policies.corca.rules.base import Neighborhood, RuleConstants

ON_WALL_M = 1e-6
"""A gap whose middle lies this close to a wall is closed (a wall joins its two sides)."""


@njit(cache=True)
def _closest(px: float, py: float, wall: np.ndarray) -> tuple[float, float]:
    """The point of segment ``wall`` ``(ax, ay, bx, by)`` closest to ``(px, py)``."""
    ax, ay, bx, by = wall[0], wall[1], wall[2], wall[3]
    dx, dy = bx - ax, by - ay
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0.0 else ((px - ax) * dx + (py - ay) * dy) / length2
    t = min(1.0, max(0.0, t))
    return ax + t * dx, ay + t * dy


@njit(cache=True)
def _on_wall(x: float, y: float, walls: np.ndarray) -> bool:
    """Whether ``(x, y)`` lies on one of ``walls`` (within :data:`ON_WALL_M`)."""
    for w in range(walls.shape[0]):
        qx, qy = _closest(x, y, walls[w])
        if math.hypot(qx - x, qy - y) < ON_WALL_M:
            return True
    return False


@njit(cache=True)
def passages(walls: np.ndarray) -> np.ndarray:
    """The open gaps between a wall end and another wall, ``(p, 3)`` rows ``(x, y, width)``.

    For every end of every segment, the nearest point of each other segment that does not
    touch that end; the gap counts when its middle ``(x, y)`` is not on a wall. ``walls`` are
    ``(m, 4)`` segments ``(ax, ay, bx, by)``. The map is fixed, so the controller computes this
    once per map (:class:`~corca_env.policies.corca.policy.CorcaController`).
    """
    m = walls.shape[0]
    out = np.empty((2 * m * m, 3))
    count = 0
    for a in range(m):
        for end in range(2):
            px, py = walls[a, 2 * end], walls[a, 2 * end + 1]
            for b in range(m):
                if b == a:
                    continue
                qx, qy = _closest(px, py, walls[b])
                gap = math.hypot(qx - px, qy - py)
                if gap < ON_WALL_M:
                    continue
                cx, cy = 0.5 * (px + qx), 0.5 * (py + qy)
                if not _on_wall(cx, cy, walls):
                    out[count, 0], out[count, 1], out[count, 2] = cx, cy, gap
                    count += 1
    return out[:count]


@njit(cache=True)
def _near(x: float, y: float, gaps: np.ndarray, width_m: float, range_m: float) -> bool:
    """Whether ``(x, y)`` is within ``range_m`` of a gap narrower than ``width_m``."""
    for p in range(gaps.shape[0]):
        near = math.hypot(gaps[p, 0] - x, gaps[p, 1] - y) < range_m
        if near and gaps[p, 2] < width_m:
            return True
    return False


@njit(cache=True)
def near_passage(position: np.ndarray, gaps: np.ndarray, combined: float) -> bool:
    """Whether ``position`` is at a passage for a pair of combined radius ``combined``."""
    return _near(position[0], position[1], gaps, 2.0 * combined, combined)


@njit(cache=True)
def coming_out(nb: Neighborhood, gaps: np.ndarray, c: RuleConstants) -> np.ndarray:
    """Which neighbours, near a passage that this robot is not near, move towards it.

    Args:
        nb: The robot's view.
        gaps: :func:`passages` of the known walls.
        c: Rule thresholds (``moving_mps``, ``passage_range_m``).
    """
    k = nb.rel_pos.shape[0]
    out = np.zeros(k, dtype=np.bool_)
    if gaps.shape[0] == 0:
        return out
    x, y = nb.position[0], nb.position[1]
    for j in range(k):
        vx, vy = nb.neighbor_vel[j, 0], nb.neighbor_vel[j, 1]
        px, py = nb.rel_pos[j, 0], nb.rel_pos[j, 1]
        moving = math.hypot(vx, vy) >= c.moving_mps
        towards = px * vx + py * vy < 0.0
        if not moving or not towards or math.hypot(px, py) > c.passage_range_m:
            continue
        width, reach = 2.0 * nb.combined[j], nb.combined[j]
        there = _near(x + px, y + py, gaps, width, reach)
        out[j] = there and not _near(x, y, gaps, width, reach)
    return out


@njit(cache=True)
def give_way(shares: np.ndarray, out: np.ndarray) -> None:
    """The whole avoidance (share 1) for each robot coming out of a passage."""
    for j in range(out.shape[0]):
        if out[j]:
            shares[j] = 1.0


@njit(cache=True)
def waits(nb: Neighborhood, out: np.ndarray) -> bool:
    """Whether the own way leads at a robot coming out (it is ahead of the line across)."""
    e = nb.direction
    for j in range(out.shape[0]):
        if out[j] and nb.rel_pos[j, 0] * e[0] + nb.rel_pos[j, 1] * e[1] > 0.0:
            return True
    return False
