"""Antipodal swap: robots on a circle each cross to the opposite point (exact or jittered)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from corca_env.config import require
from corca_env.scenarios.spec import ScenarioSpec, box_polygon, box_walls, facing


@dataclass(frozen=True)
class AntipodalParams:
    """Attributes: robot count, circle radius, start jitter (0 = exact symmetry), wall margin."""

    num_robots: int = 8
    radius_m: float = 4.0
    jitter_m: float = 0.0
    wall_margin_m: float = 1.5
    duration_s: float = 60.0

    def __post_init__(self) -> None:
        require(self.num_robots >= 1, "scenario.params.num_robots", self.num_robots, ">= 1")
        require(self.radius_m > 0, "scenario.params.radius_m", self.radius_m, "> 0")
        require(self.jitter_m >= 0, "scenario.params.jitter_m", self.jitter_m, ">= 0")
        require(self.wall_margin_m > 0, "scenario.params.wall_margin_m", self.wall_margin_m, "> 0")
        require(self.duration_s > 0, "scenario.params.duration_s", self.duration_s, "> 0")


def build(params: AntipodalParams, robot_radius_m: float, rng: np.random.Generator) -> ScenarioSpec:
    """Robots evenly spaced on a circle, each aiming at its antipode, inside a square room."""
    angles = 2 * np.pi * np.arange(params.num_robots) / params.num_robots
    ring = params.radius_m * np.column_stack((np.cos(angles), np.sin(angles)))
    starts = ring + rng.uniform(-params.jitter_m, params.jitter_m, ring.shape)
    goals = -ring
    half = params.radius_m + params.wall_margin_m
    return ScenarioSpec(
        name="antipodal",
        walls=box_walls(-half, -half, half, half),
        starts=facing(starts, goals),
        waypoints=goals[:, None, :],
        max_speeds_mps=np.full(params.num_robots, np.inf),
        bounds=(-half, -half, half, half),
        duration_s=params.duration_s,
        episodic=True,
        free_space=box_polygon(-half, -half, half, half),
    )
