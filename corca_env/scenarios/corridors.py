"""Corridor scenarios: two groups meeting head-on, and one-way traffic with mixed speeds."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from corca_env.config import require, require_positive
from corca_env.scenarios.spec import ScenarioSpec, box_polygon, box_walls


@dataclass(frozen=True)
class CorridorHeadonParams:
    """A corridor two bounding discs wide; half the robots start at each end, two abreast.

    Attributes:
        num_robots: Even robot count, split between the two ends.
        width_m: Corridor width (default: two bounding-disc diameters plus a little).
        length_m: Corridor length between its closed ends.
        row_spacing_m: Distance between successive rows of a group.
        jitter_m: Seeded uniform jitter of each start coordinate (0 = the same case every seed).
        duration_s: Episode length.
    """

    num_robots: int = 8
    width_m: float = 2.0
    length_m: float = 10.0
    row_spacing_m: float = 1.0
    jitter_m: float = 0.05
    duration_s: float = 90.0

    def __post_init__(self) -> None:
        require(
            self.num_robots >= 2 and self.num_robots % 2 == 0,
            "scenario.params.num_robots",
            self.num_robots,
            "an even integer >= 2",
        )
        require_positive(
            self, "scenario.params.", "width_m", "length_m", "row_spacing_m", "duration_s"
        )
        require(self.jitter_m >= 0, "scenario.params.jitter_m", self.jitter_m, ">= 0")


def build_headon(
    params: CorridorHeadonParams, robot_radius_m: float, rng: np.random.Generator
) -> ScenarioSpec:
    """Each group starts near one end and aims at the other group's start formation."""
    per_side = params.num_robots // 2
    rows = np.arange(per_side) // 2
    lane = np.where(np.arange(per_side) % 2 == 0, 1.0, -1.0) * params.width_m / 4
    if per_side % 2:
        lane[-1] = 0.0  # an odd robot out walks the centreline
    x = params.length_m / 2 - robot_radius_m - 0.3 - rows * params.row_spacing_m
    left = np.column_stack((-x, lane))
    right = np.column_stack((x, -lane))
    starts_xy = np.concatenate((left, right))
    goals = np.concatenate((right * [1, -1], left * [1, -1]))
    starts_xy = starts_xy + rng.uniform(-params.jitter_m, params.jitter_m, starts_xy.shape)
    headings = np.concatenate((np.zeros(per_side), np.full(per_side, np.pi)))
    half_l, half_w = params.length_m / 2, params.width_m / 2
    return ScenarioSpec(
        name="corridor_headon",
        walls=box_walls(-half_l, -half_w, half_l, half_w),
        starts=np.column_stack((starts_xy, headings)),
        waypoints=goals[:, None, :],
        max_speeds_mps=np.full(params.num_robots, np.inf),
        bounds=(-half_l, -half_w - 0.5, half_l, half_w + 0.5),
        duration_s=params.duration_s,
        episodic=True,
        free_space=box_polygon(-half_l, -half_w, half_l, half_w),
    )


@dataclass(frozen=True)
class OvertakingParams:
    """One-way corridor: slow robots in front, fast ones behind, whose goals lie further ahead.

    Attributes:
        num_robots: Robot count; the front half is slow.
        width_m: Corridor width. The default leaves room on both sides of a robot parked
            anywhere within the goal tolerance (0.3 m) of its centreline goal for a C-ORCA
            robot squeezing past on diff: half the width >= 0.3 + parked radius and clearance
            (0.488) + two squeeze discs (2 x 0.508); the full-speed discs (2 x 0.558) fit on
            both sides within 0.246 m of the goal. At 3.0 m no fast robot's ORCA disc fits
            beside a robot parked on the centreline.
        spacing_m: Gap between successive robots in the start column.
        slow_speed_mps: Speed cap of the slow robots (the fast ones use the robot limit).
        jitter_m: Seeded uniform jitter of each start coordinate (0 = the same case every seed).
        duration_s: Episode length.
    """

    num_robots: int = 8
    width_m: float = 3.7
    spacing_m: float = 1.5
    slow_speed_mps: float = 0.3
    jitter_m: float = 0.05
    duration_s: float = 120.0

    def __post_init__(self) -> None:
        require(self.num_robots >= 2, "scenario.params.num_robots", self.num_robots, ">= 2")
        require_positive(
            self, "scenario.params.", "width_m", "spacing_m", "slow_speed_mps", "duration_s"
        )
        require(self.jitter_m >= 0, "scenario.params.jitter_m", self.jitter_m, ">= 0")


def build_overtaking(
    params: OvertakingParams, robot_radius_m: float, rng: np.random.Generator
) -> ScenarioSpec:
    """A column along the centreline; the goal column is in reverse order, so fast robots pass."""
    n = params.num_robots
    column = np.arange(n) * params.spacing_m
    length = 2 * column[-1] + 8.0
    start_x = -length / 2 + robot_radius_m + 0.5 + column[::-1]  # robot 0 in front
    goal_x = length / 2 - robot_radius_m - 0.5 - column[::-1]  # robot 0 gets the rearmost goal
    half_w = params.width_m / 2
    start_xy = np.column_stack((start_x, np.zeros(n)))
    start_xy += rng.uniform(-params.jitter_m, params.jitter_m, start_xy.shape)
    return ScenarioSpec(
        name="overtaking",
        walls=box_walls(-length / 2, -half_w, length / 2, half_w),
        starts=np.column_stack((start_xy, np.zeros(n))),
        waypoints=np.column_stack((goal_x, np.zeros(n)))[:, None, :],
        max_speeds_mps=np.where(np.arange(n) < n // 2, params.slow_speed_mps, np.inf),
        bounds=(-length / 2, -half_w - 0.5, length / 2, half_w + 0.5),
        duration_s=params.duration_s,
        episodic=True,
        free_space=box_polygon(-length / 2, -half_w, length / 2, half_w),
    )
