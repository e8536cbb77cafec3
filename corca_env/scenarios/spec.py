"""The scenario spec: pure data that the env turns into a pymunk world, plus its validation."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from corca_env.config import ConfigError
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
        """Reject overlapping starts and starts or first goals inside walls.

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
        for label, points in (("start", xy), ("goal", self.waypoints[:, 0])):
            clearance = point_segment_distance(points, self.walls).min(axis=1)
            k = int(np.argmin(clearance))
            if clearance[k] < radius_m:
                raise ConfigError(
                    f"scenario '{self.name}': {label} of robot_{k} {points[k].round(3).tolist()} "
                    f"is inside a wall: clearance {clearance[k]:.3f} m, need >= {radius_m:.3f} m"
                )


def box_walls(xmin: float, ymin: float, xmax: float, ymax: float) -> np.ndarray:
    """The four walls of an axis-aligned rectangle, ``(4, 2, 2)``."""
    corners = np.array([[xmin, ymin], [xmax, ymin], [xmax, ymax], [xmin, ymax]], dtype=float)
    return np.stack((corners, np.roll(corners, -1, axis=0)), axis=1)


def facing(starts_xy: np.ndarray, goals_xy: np.ndarray) -> np.ndarray:
    """Start poses ``(N, 3)`` at ``starts_xy`` heading straight for ``goals_xy``."""
    delta = goals_xy - starts_xy
    return np.column_stack((starts_xy, np.arctan2(delta[:, 1], delta[:, 0])))
