"""The scenario spec: pure data that the env turns into a pymunk world, plus its validation."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from corca_env.config import MAX_DURATION_S, ConfigError
from corca_env.geometry import point_segment_distance


@dataclass(frozen=True)
class ScenarioSpec:
    """Walls, starts and goal schedule of one episode.

    Attributes:
        name: Scenario name.
        walls: Wall segments, ``(W, 2, 2)``.
        starts: Start poses, ``(N, 3)`` rows ``(x, y, heading)``.
        waypoints: Goal schedule, ``(N, K, 2)``: robot ``i`` heads for ``waypoints[i, 0]`` first
            and, when roaming, for ``waypoints[i, k % K]`` after its ``k``-th arrival.
        max_speeds_mps: Per-robot speed caps, ``(N,)``.
        bounds: ``(xmin, ymin, xmax, ymax)`` of the area to draw.
        duration_s: Episode length.
        episodic: True when each robot has one goal (success is defined); False for roaming.
        waypoint_pool: Roaming only: the set each next goal is drawn from on arrival (uniformly,
            among the waypoints no robot is heading for), instead of cycling ``waypoints``.
        free_space: The walls' inside as a polygon ``(P, 2)`` (its vertices in order), which
            every start and waypoint must lie in; ``None`` (a user's builder may leave it out):
            a point counts as inside when rays in 64 directions from it all meet a wall.
    """

    name: str
    walls: np.ndarray
    starts: np.ndarray
    waypoints: np.ndarray
    max_speeds_mps: np.ndarray
    bounds: tuple[float, float, float, float]
    duration_s: float
    episodic: bool
    waypoint_pool: np.ndarray | None = None
    free_space: np.ndarray | None = None

    @property
    def num_robots(self) -> int:
        """Number of robots."""
        return len(self.starts)

    def goal_cycle(self) -> np.ndarray:
        """Waypoints visited when roaming; a one-goal scenario shuttles between goal and start."""
        if self.waypoints.shape[1] > 1:
            return self.waypoints
        return np.concatenate((self.waypoints, self.starts[:, None, :2]), axis=1)

    def validate(self, radius_m: float) -> None:
        """Reject overlapping starts, and starts or goals inside walls or outside the walls.

        Args:
            radius_m: Bounding-disc radius of the robots.

        Raises:
            ConfigError: Naming the robot, the position and the rule broken.
        """
        n = self.num_robots
        if n < 1:
            raise ConfigError(
                f"scenario '{self.name}': num_robots={n} is not allowed: expected >= 1"
            )
        self._check_numbers()
        xy = self.starts[:, :2]
        gap = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))
        np.fill_diagonal(gap, np.inf)
        i, j = np.unravel_index(np.argmin(gap), gap.shape)
        if gap[i, j] < 2 * radius_m:
            raise ConfigError(
                f"scenario '{self.name}': starts of robot_{i} {xy[i].round(3).tolist()} and "
                f"robot_{j} {xy[j].round(3).tolist()} overlap: centres {gap[i, j]:.3f} m apart, "
                f"need >= {2 * radius_m:.3f} m"
            )
        if len(self.walls) == 0:
            return
        for label, points in self._labelled_points():
            clearance = point_segment_distance(points, self.walls).min(axis=1)
            k = int(np.argmin(clearance))
            if clearance[k] < radius_m:
                raise ConfigError(
                    f"scenario '{self.name}': {label(k)} {points[k].round(3).tolist()} "
                    f"is inside a wall: clearance {clearance[k]:.3f} m, need >= {radius_m:.3f} m"
                )
            inside = (
                points_in_polygon(points, self.free_space)
                if self.free_space is not None
                else enclosed_by(points, self.walls)
            )
            if not inside.all():
                k = int(np.flatnonzero(~inside)[0])
                raise ConfigError(
                    f"scenario '{self.name}': {label(k)} {points[k].round(3).tolist()} is "
                    f"outside the walls: enlarge the layout (e.g. its length or side parameter) "
                    f"or move the robots in"
                )

    def _labelled_points(self) -> list[tuple[Any, np.ndarray]]:
        """Starts, every waypoint and the roaming pool, each with a labeller for errors."""
        k_legs = self.waypoints.shape[1]
        groups: list[tuple[Any, np.ndarray]] = [
            (lambda k: f"start of robot_{k}", self.starts[:, :2]),
            (
                (lambda k: f"goal of robot_{k}")
                if k_legs == 1
                else (lambda k: f"goal {k % k_legs} of robot_{k // k_legs}"),
                self.waypoints.reshape(-1, 2),
            ),
        ]
        if self.waypoint_pool is not None:
            groups.append((lambda k: f"roaming waypoint {k}", self.waypoint_pool))
        return groups

    def _check_numbers(self) -> None:
        """Every coordinate finite and within :data:`MAX_EXTENT_M`; the duration bounded."""
        arrays = {"walls": self.walls, "starts": self.starts, "waypoints": self.waypoints}
        for label, array in arrays.items():
            values = np.asarray(array, dtype=float)
            if values.size and not (
                np.isfinite(values).all() and np.abs(values).max() <= MAX_EXTENT_M
            ):
                raise ConfigError(
                    f"scenario '{self.name}': {label} reach {np.abs(values).max():.3g} m: "
                    f"expected finite coordinates within {MAX_EXTENT_M:g} m of the origin "
                    "(lower the layout's lengths)"
                )
        if not (0 < self.duration_s <= MAX_DURATION_S):
            raise ConfigError(
                f"scenario.params.duration_s={self.duration_s!r} is not allowed: expected "
                f"0 < duration_s <= {MAX_DURATION_S:g} s"
            )


MAX_EXTENT_M = 1e5
"""Layout coordinates beyond this many metres are refused (physics in float64 loses precision)."""


def points_in_polygon(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Even-odd test of points ``(P, 2)`` against a polygon ``(V, 2)``, ``(P,)`` bool."""
    x, y = points[:, 0:1], points[:, 1:2]
    a, b = polygon, np.roll(polygon, -1, axis=0)
    straddle = (a[None, :, 1] > y) != (b[None, :, 1] > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        cross_x = a[None, :, 0] + (y - a[None, :, 1]) * (b[None, :, 0] - a[None, :, 0]) / (
            b[None, :, 1] - a[None, :, 1]
        )
    return np.asarray((straddle & (x < cross_x)).sum(axis=1) % 2 == 1)


def enclosed_by(points: np.ndarray, walls: np.ndarray, rays: int = 64) -> np.ndarray:
    """Whether rays in ``rays`` directions from each point all meet a wall, ``(P,)`` bool."""
    angles = 2 * np.pi * (np.arange(rays) + 0.5) / rays
    d = np.column_stack((np.cos(angles), np.sin(angles)))  # (R, 2)
    a, e = walls[:, 0], walls[:, 1] - walls[:, 0]  # (W, 2)
    rel = a[None, :, :] - points[:, None, :]  # (P, W, 2)
    denom = d[:, None, 0] * e[None, :, 1] - d[:, None, 1] * e[None, :, 0]  # (R, W)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (
            rel[:, None, :, 0] * e[None, None, :, 1] - rel[:, None, :, 1] * e[None, None, :, 0]
        ) / (denom[None])
        u = (
            rel[:, None, :, 0] * d[None, :, None, 1] - rel[:, None, :, 1] * d[None, :, None, 0]
        ) / (denom[None])
    hit = (t > 0) & (u >= 0) & (u <= 1)  # (P, R, W)
    return np.asarray(hit.any(axis=2).all(axis=1))


def box_polygon(xmin: float, ymin: float, xmax: float, ymax: float) -> np.ndarray:
    """The inside of an axis-aligned rectangle as a polygon, ``(4, 2)``."""
    return np.array([[xmin, ymin], [xmax, ymin], [xmax, ymax], [xmin, ymax]], dtype=float)


def box_walls(xmin: float, ymin: float, xmax: float, ymax: float) -> np.ndarray:
    """The four walls of an axis-aligned rectangle, ``(4, 2, 2)``."""
    corners = np.array([[xmin, ymin], [xmax, ymin], [xmax, ymax], [xmin, ymax]], dtype=float)
    return np.stack((corners, np.roll(corners, -1, axis=0)), axis=1)


def facing(starts_xy: np.ndarray, goals_xy: np.ndarray) -> np.ndarray:
    """Start poses ``(N, 3)`` at ``starts_xy`` heading straight for ``goals_xy``.

    The headings come from ``math.atan2``, not ``np.arctan2``: numpy dispatches the latter to
    CPU-specific SIMD code (AVX-512 or not) whose last bit differs between machines, and a start
    heading one bit off grows into another episode (on sonar perception, and in hour-long
    roaming on exact perception too).
    """
    delta = goals_xy - starts_xy
    headings = [math.atan2(dy, dx) for dx, dy in delta.tolist()]
    return np.column_stack((starts_xy, np.array(headings, dtype=float)))
