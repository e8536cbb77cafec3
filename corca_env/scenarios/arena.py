"""Open walled arenas: random starts and goals, and the paper's roaming protocol."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from corca_env.config import ConfigError, require, require_positive
from corca_env.scenarios.spec import ScenarioSpec, box_polygon, box_walls, facing


@dataclass(frozen=True)
class RandomArenaParams:
    """Random starts and goals in a square room whose area grows with the robot count.

    Attributes:
        num_robots: Robot count.
        side_m: Side of the room for 8 robots; scaled by sqrt(num_robots / 8).
        clearance_m: Extra gap kept between robots, and to walls, when drawing positions (goals
            are a further robot diameter apart: see :func:`build_random_arena`).
        duration_s: Episode length.
    """

    num_robots: int = 8
    side_m: float = 8.0
    clearance_m: float = 0.3
    duration_s: float = 60.0

    def __post_init__(self) -> None:
        require(self.num_robots >= 1, "scenario.params.num_robots", self.num_robots, ">= 1")
        require_positive(self, "scenario.params.", "side_m", "duration_s")
        require(self.clearance_m >= 0, "scenario.params.clearance_m", self.clearance_m, ">= 0")


RESTARTS = 20
"""Fresh starts of :func:`_draw_separated` before a layout is declared infeasible."""


def _draw_separated(
    count: int, half: float, min_gap: float, rng: np.random.Generator, label: str
) -> np.ndarray:
    """Rejection-sample ``count`` points in ``[-half, half]^2`` at least ``min_gap`` apart.

    Points are added one by one; when the first ones leave no room for the rest (about one
    draw in 1,500 for the default arena), the draw starts over from the same generator, up to
    ``RESTARTS`` times, so that a feasible layout never fails by bad luck.
    """
    for _ in range(RESTARTS):
        points = np.empty((0, 2))
        for _ in range(1000 * count):
            candidate = rng.uniform(-half, half, 2)
            if len(points) == 0 or np.min(np.hypot(*(points - candidate).T)) >= min_gap:
                points = np.vstack((points, candidate))
                if len(points) == count:
                    return points
    raise ConfigError(
        f"random_arena: cannot place {count} {label}s {min_gap:.2f} m apart in a "
        f"{2 * half:.2f} m square: enlarge scenario.params.side_m or lower num_robots"
    )


def build_random_arena(
    params: RandomArenaParams, robot_radius_m: float, rng: np.random.Generator
) -> ScenarioSpec:
    """Seeded random starts, goals and headings, all clear of each other and of the walls.

    Starts are one robot diameter plus the clearance apart; goals two diameters plus the
    clearance, so that a robot always fits between two robots parked at their goals. With goals
    only one diameter apart, parked robots closed gaps that goal seeking is drawn into: ORCA
    stopped wedged between two of them in 6 of the first 20 seeds, a trap of the layout.
    """
    side = params.side_m * np.sqrt(params.num_robots / 8)
    half = side / 2
    inner = half - robot_radius_m - params.clearance_m
    gap = 2 * robot_radius_m + params.clearance_m
    _check_arena_room(params, robot_radius_m, side, inner, gap + 2 * robot_radius_m)
    starts = _draw_separated(params.num_robots, inner, gap, rng, "start")
    goals = _draw_separated(params.num_robots, inner, gap + 2 * robot_radius_m, rng, "goal")
    headings = rng.uniform(-np.pi, np.pi, params.num_robots)
    return ScenarioSpec(
        name="random_arena",
        walls=box_walls(-half, -half, half, half),
        starts=np.column_stack((starts, headings)),
        waypoints=goals[:, None, :],
        max_speeds_mps=np.full(params.num_robots, np.inf),
        bounds=(-half, -half, half, half),
        duration_s=params.duration_s,
        episodic=True,
        free_space=box_polygon(-half, -half, half, half),
    )


HEX_DENSITY = math.pi / math.sqrt(12)
"""Densest packing of equal discs in the plane; no finite packing in a square does better."""


def _check_arena_room(
    params: RandomArenaParams, robot_radius_m: float, side: float, inner: float, goal_gap: float
) -> None:
    """Refuse rooms that cannot hold the robots, whatever the seed (before any draw).

    Goals are ``goal_gap`` apart with centres in a square of side ``2 * inner``: discs of
    diameter ``goal_gap`` about them pack into a square of side ``2 * inner + goal_gap``, so
    ``num_robots * pi / 4 * goal_gap**2`` cannot exceed that square's area times the hexagonal
    packing density.
    """
    scale = math.sqrt(params.num_robots / 8)
    smallest = 2 * (robot_radius_m + params.clearance_m) / scale
    require(
        inner > 0,
        "scenario.params.side_m",
        params.side_m,
        f"> {smallest:.3f} m: a robot (radius {robot_radius_m:.3f} m) plus clearance_m on each "
        f"side must fit in the room (side_m * sqrt(num_robots / 8) = {side:.3f} m)",
    )
    needed = params.num_robots * math.pi / 4 * goal_gap**2 / HEX_DENSITY
    if (2 * inner + goal_gap) ** 2 < needed:
        least = (math.sqrt(needed) - goal_gap + 2 * (robot_radius_m + params.clearance_m)) / scale
        raise ConfigError(
            f"scenario.params.side_m={params.side_m!r} is not allowed: expected >= {least:.3f} m "
            f"to place {params.num_robots} goals {goal_gap:.3f} m apart (even packed densely); "
            "or lower num_robots or clearance_m"
        )


@dataclass(frozen=True)
class RoamingParams:
    """The paper's protocol: robots in a small walled room, each sent to waypoint after waypoint.

    Attributes:
        num_robots: Robot count.
        waypoints: Size of the waypoint set, spaced evenly on a circle (more than the robots,
            so that a robot always finds a waypoint no one else is heading for).
        side_m: Side of the square room.
        ring_radius_m: Radius of the waypoint circle.
        jitter_m: Uniform jitter of the start positions.
        duration_s: Episode length (the paper: 3600 s).
    """

    num_robots: int = 8
    waypoints: int = 16
    side_m: float = 10.0
    ring_radius_m: float = 4.0
    jitter_m: float = 0.05
    duration_s: float = 3600.0

    def __post_init__(self) -> None:
        require(self.num_robots >= 2, "scenario.params.num_robots", self.num_robots, ">= 2")
        require(
            self.waypoints >= 2 * self.num_robots,
            "scenario.params.waypoints",
            self.waypoints,
            f">= 2 * num_robots = {2 * self.num_robots} (each robot starts on a waypoint and "
            "heads first for a different one that is nobody's start)",
        )
        require(
            0 < self.ring_radius_m < self.side_m / 2,
            "scenario.params.ring_radius_m",
            self.ring_radius_m,
            f"0 < radius < side_m / 2 = {self.side_m / 2}",
        )
        require(self.jitter_m >= 0, "scenario.params.jitter_m", self.jitter_m, ">= 0")
        require(self.duration_s > 0, "scenario.params.duration_s", self.duration_s, "> 0")


def build_roaming(
    params: RoamingParams, robot_radius_m: float, rng: np.random.Generator
) -> ScenarioSpec:
    """Robots start on the waypoint circle facing its centre (so facing each other).

    Robot ``i`` starts at waypoint ``i * waypoints // num_robots``; its first goal is a distinct
    random waypoint that is nobody's start. On every arrival the env draws the next goal from
    the waypoints no robot is heading for (:attr:`ScenarioSpec.waypoint_pool`), so two robots
    never share a goal: a shared goal would pile robots up at one point, a deadlock of the task
    assignment rather than of collision avoidance. (Sending every robot to the opposite point
    would start with the exactly symmetric antipodal swap: that is the ``antipodal`` scenario.)
    """
    n, m = params.num_robots, params.waypoints
    angles = 2 * np.pi * np.arange(m) / m
    pool = params.ring_radius_m * np.column_stack((np.cos(angles), np.sin(angles)))
    start_index = np.arange(n) * m // n
    others = np.setdiff1d(np.arange(m), start_index)
    first = rng.choice(others, size=n, replace=False)
    starts = pool[start_index] + rng.uniform(-params.jitter_m, params.jitter_m, (n, 2))
    half = params.side_m / 2
    return ScenarioSpec(
        name="roaming",
        walls=box_walls(-half, -half, half, half),
        starts=facing(starts, np.zeros_like(starts)),
        waypoints=pool[first][:, None, :],
        max_speeds_mps=np.full(n, np.inf),
        bounds=(-half, -half, half, half),
        duration_s=params.duration_s,
        episodic=False,
        waypoint_pool=pool,
        free_space=box_polygon(-half, -half, half, half),
    )
