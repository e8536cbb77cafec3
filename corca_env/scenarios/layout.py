"""Checks of a scenario's layout that hold for every seed, made once per configuration.

A builder draws its starts from the episode's generator, so one draw passing proves nothing for
the next ``reset(seed)``. Where the randomness is a start jitter (each coordinate uniform in
``[-jitter_m, jitter_m]``), the worst case is known exactly: every start lies in the square of
half-side ``jitter_m`` about its nominal (jitter 0) position. The layout is valid for every seed
if and only if (up to the open end of the uniform interval) these squares keep

* pairwise: two starts' squares at least a robot diameter apart; for nominal offsets ``dx, dy``
  the closest two points of the squares are ``hypot(max(|dx| - 2j, 0), max(|dy| - 2j, 0))``
  apart;
* walls: every square at least a robot radius from every wall segment. A square and a segment
  either intersect (separating-axis test) or are closest at a corner of one of them, so the
  distance is the smallest of corner-to-segment and endpoint-to-square distances.

:func:`check_layout` refuses a jitter above that bound with the largest allowed value.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import warnings
from typing import Any

import numpy as np

from corca_env.config import ConfigError
from corca_env.geometry import point_segment_distance

MAX_ROBOTS = 100_000
"""More robots than this are refused (memory grows with the count; 10,000 took 2.45 GB)."""
WARN_ROBOTS = 2_000
"""Above this count a warning says what to expect (10,000 robots: 52 s to build, 2.45 GB)."""


def check_robot_count(num_robots: int) -> None:
    """Refuse impossible robot counts; warn about very large ones.

    Raises:
        ConfigError: Above :data:`MAX_ROBOTS`.
    """
    if num_robots > MAX_ROBOTS:
        raise ConfigError(
            f"scenario.params.num_robots={num_robots} is not allowed: expected <= {MAX_ROBOTS}"
        )
    if num_robots > WARN_ROBOTS:
        warnings.warn(
            f"scenario.params.num_robots={num_robots}: very large fleets are slow and memory-"
            f"hungry (10,000 robots took 52 s to build and 2.45 GB)",
            stacklevel=3,
        )


def square_segment_distance(centres: np.ndarray, half: float, walls: np.ndarray) -> np.ndarray:
    """Distance between axis-aligned squares and segments, ``(P, W)`` (0 where they meet).

    Args:
        centres: Square centres ``(P, 2)``.
        half: Half-side of every square.
        walls: Segments ``(W, 2, 2)``.
    """
    p, w = len(centres), len(walls)
    if p == 0 or w == 0:
        return np.full((p, w), np.inf)
    if half == 0:
        return point_segment_distance(centres, walls)
    offsets = np.array([[-half, -half], [half, -half], [half, half], [-half, half]])
    corners = (centres[:, None, :] + offsets[None]).reshape(-1, 2)
    corner_d = point_segment_distance(corners, walls).reshape(p, 4, w).min(axis=1)
    ends = walls.reshape(-1, 2)  # (2W, 2): a0, b0, a1, b1, ...
    gap = np.abs(centres[:, None, :] - ends[None]) - half
    end_d = np.hypot(*np.maximum(gap, 0.0).transpose(2, 0, 1)).reshape(p, w, 2).min(axis=2)
    a, b = walls[:, 0], walls[:, 1]
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    over_x = (centres[:, None, 0] + half >= lo[None, :, 0]) & (
        centres[:, None, 0] - half <= hi[None, :, 0]
    )
    over_y = (centres[:, None, 1] + half >= lo[None, :, 1]) & (
        centres[:, None, 1] - half <= hi[None, :, 1]
    )
    d = b - a
    normal = np.column_stack((-d[:, 1], d[:, 0]))
    offset = np.einsum("wk,wk->w", normal, a)
    reach = half * np.abs(normal).sum(axis=1)
    over_n = np.abs(centres @ normal.T - offset[None]) <= reach[None]
    meet = over_x & over_y & over_n
    return np.where(meet, 0.0, np.minimum(corner_d, end_d))


def _pairs_ok(xy: np.ndarray, jitter: float, diameter: float) -> bool:
    """Whether every two starts' jitter squares stay a robot diameter apart.

    Sort and sweep on x: only pairs less than ``diameter + 2 * jitter`` apart in x can fail.
    """
    order = xy[np.argsort(xy[:, 0], kind="stable")]
    reach = diameter + 2 * jitter
    for k in range(1, len(order)):
        delta = np.abs(order[k:] - order[:-k])
        near = delta[:, 0] < reach
        if not near.any():
            return True  # sorted by x: pairs further apart in the order are further in x
        gap = np.maximum(delta[near] - 2 * jitter, 0.0)
        if np.any(np.hypot(gap[:, 0], gap[:, 1]) < diameter):
            return False
    return True


def _walls_ok(xy: np.ndarray, jitter: float, walls: np.ndarray, radius: float) -> bool:
    return bool(np.all(square_segment_distance(xy, jitter, walls) >= radius))


def max_jitter_m(nominal_xy: np.ndarray, walls: np.ndarray, radius_m: float, upper: float) -> float:
    """The largest jitter up to ``upper`` for which every draw keeps the layout valid."""

    def ok(j: float) -> bool:
        return _pairs_ok(nominal_xy, j, 2 * radius_m) and _walls_ok(nominal_xy, j, walls, radius_m)

    if ok(upper):
        return upper
    low, high = 0.0, upper
    for _ in range(40):
        mid = (low + high) / 2
        low, high = (mid, high) if ok(mid) else (low, mid)
    return math.floor(low * 1e4) / 1e4  # rounded down: the bound printed is itself allowed


def check_layout(name: str, params: Any, radius_m: float, build: Any) -> None:
    """Refuse layouts that some seed would break (once per configuration, then cached).

    ``build`` is the scenario's builder ``(params, radius_m, rng) -> ScenarioSpec``.

    Raises:
        ConfigError: Naming the parameter, its value and the allowed maximum.
    """
    try:
        _check_layout_cached(name, params, radius_m, build)
    except TypeError as err:  # unhashable params of a user's builder: check without the cache
        if "unhashable" not in str(err):
            raise
        _check_layout(name, params, radius_m, build)


@functools.lru_cache(maxsize=256)
def _check_layout_cached(name: str, params: Any, radius_m: float, build: Any) -> None:
    _check_layout(name, params, radius_m, build)


def _check_layout(name: str, params: Any, radius_m: float, build: Any) -> None:
    jitter = getattr(params, "jitter_m", None)
    if (
        not isinstance(jitter, float)
        or jitter <= 0
        or not dataclasses.is_dataclass(params)
        or isinstance(params, type)
    ):
        return
    nominal = build(dataclasses.replace(params, jitter_m=0.0), radius_m, np.random.default_rng(0))
    nominal.validate(radius_m)  # the jitter-free layout itself must be valid
    xy = np.asarray(nominal.starts[:, :2], dtype=float)
    allowed = max_jitter_m(xy, np.asarray(nominal.walls, dtype=float), radius_m, jitter)
    if allowed < jitter:
        raise ConfigError(
            f"scenario.params.jitter_m={jitter!r} is not allowed: expected <= {allowed:.4f} m "
            f"for this layout (the free room around the starts: a start jittered by up to "
            f"jitter_m in x and y must stay {2 * radius_m:.3f} m from every other start and "
            f"{radius_m:.3f} m from every wall, for every seed)"
        )
