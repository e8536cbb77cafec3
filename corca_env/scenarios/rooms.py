"""Walled layouts with a bottleneck: a four-way crossing and a doorway between two rooms."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from corca_env.config import require, require_positive
from corca_env.scenarios.spec import ScenarioSpec, box_polygon, box_walls, facing


@dataclass(frozen=True)
class CrossingParams:
    """Four corridors meeting at a square junction; robots cross straight over.

    Attributes:
        num_robots: A multiple of 4, split evenly over the arms.
        arm_width_m: Width of each arm.
        arm_length_m: Distance from the centre to the closed end of each arm.
        first_offset_m: Distance of the nearest robot of an arm from the centre.
        spacing_m: Gap between robots of the same arm.
        walled: False removes the corner walls (an open crossing in a square room).
        duration_s: Episode length.
    """

    num_robots: int = 8
    arm_width_m: float = 3.0
    arm_length_m: float = 6.0
    first_offset_m: float = 2.5
    spacing_m: float = 1.2
    walled: bool = True
    duration_s: float = 60.0

    def __post_init__(self) -> None:
        require(
            self.num_robots >= 4 and self.num_robots % 4 == 0,
            "scenario.params.num_robots",
            self.num_robots,
            "a multiple of 4",
        )
        require_positive(
            self,
            "scenario.params.",
            "arm_width_m",
            "arm_length_m",
            "first_offset_m",
            "spacing_m",
            "duration_s",
        )


def build_crossing(
    params: CrossingParams, robot_radius_m: float, rng: np.random.Generator
) -> ScenarioSpec:
    """Robots of each arm aim at the same offsets on the opposite arm."""
    per_arm = params.num_robots // 4
    offsets = params.first_offset_m + params.spacing_m * np.arange(per_arm)
    reach = float(offsets[-1]) + robot_radius_m
    require(
        reach <= params.arm_length_m,
        "scenario.params.arm_length_m",
        params.arm_length_m,
        f">= {reach:.3f} m: the farthest of the {per_arm} robots per arm (first_offset_m + "
        f"spacing_m * {per_arm - 1} + robot radius) must fit inside its arm; or lower "
        "num_robots, first_offset_m or spacing_m",
    )
    arm_angles = np.repeat(np.arange(4) * np.pi / 2, per_arm)
    dist = np.tile(offsets, 4)
    unit = np.column_stack((np.cos(arm_angles), np.sin(arm_angles)))
    starts = unit * dist[:, None]
    goals = -starts
    w, length = params.arm_width_m / 2, params.arm_length_m
    walls = (
        _crossing_walls(w, length) if params.walled else box_walls(-length, -length, length, length)
    )
    return ScenarioSpec(
        name="crossing",
        walls=walls,
        starts=facing(starts, goals),
        waypoints=goals[:, None, :],
        max_speeds_mps=np.full(params.num_robots, np.inf),
        bounds=(-length, -length, length, length),
        duration_s=params.duration_s,
        episodic=True,
        free_space=_crossing_polygon(w, length)
        if params.walled
        else box_polygon(-length, -length, length, length),
    )


def _crossing_polygon(w: float, length: float) -> np.ndarray:
    """The plus-shaped inside of the walled crossing, ``(12, 2)`` counter-clockwise."""
    if w >= length:
        return box_polygon(-length, -length, length, length)
    return np.array(
        [
            [length, -w], [length, w], [w, w], [w, length], [-w, length], [-w, w],
            [-length, w], [-length, -w], [-w, -w], [-w, -length], [w, -length], [w, -w],
        ],
        dtype=float,
    )  # fmt: skip


def _crossing_walls(w: float, length: float) -> np.ndarray:
    segments = []
    for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1)):
        corner = (sx * w, sy * w)
        segments.append((corner, (sx * w, sy * length)))
        segments.append((corner, (sx * length, sy * w)))
    for angle in np.arange(4) * np.pi / 2:
        c, s = np.cos(angle), np.sin(angle)
        segments.append(
            ((c * length - s * w, s * length + c * w), (c * length + s * w, s * length - c * w))
        )
    return np.array(segments, dtype=float)


@dataclass(frozen=True)
class DoorwayParams:
    """Two rooms joined by a gap narrower than two robots; robots on both sides swap rooms.

    Attributes:
        num_robots: Even robot count, half in each room.
        gap_m: Width of the doorway (default admits one bounding disc, not two).
        room_width_m: Extent of each room along x.
        room_height_m: Extent of the rooms along y.
        jitter_m: Seeded uniform jitter of each start coordinate (0 = the same case every seed).
        duration_s: Episode length.
    """

    num_robots: int = 8
    gap_m: float = 1.2
    room_width_m: float = 5.0
    room_height_m: float = 6.0
    jitter_m: float = 0.05
    duration_s: float = 120.0

    def __post_init__(self) -> None:
        require(
            self.num_robots >= 2 and self.num_robots % 2 == 0,
            "scenario.params.num_robots",
            self.num_robots,
            "an even integer >= 2",
        )
        require(
            0 < self.gap_m < self.room_height_m,
            "scenario.params.gap_m",
            self.gap_m,
            f"0 < gap_m < room_height_m = {self.room_height_m}",
        )
        require_positive(self, "scenario.params.", "room_width_m", "room_height_m", "duration_s")
        require(self.jitter_m >= 0, "scenario.params.jitter_m", self.jitter_m, ">= 0")


def build_doorway(
    params: DoorwayParams, robot_radius_m: float, rng: np.random.Generator
) -> ScenarioSpec:
    """Each room holds a grid of robots whose goals are the mirror grid in the other room."""
    per_side = params.num_robots // 2
    cols = int(np.ceil(np.sqrt(per_side)))
    k = np.arange(per_side)
    x = 1.5 + (params.room_width_m - 2.5) * (k // cols) / max(1, (per_side - 1) // cols)
    y_span = params.room_height_m / 2 - robot_radius_m - 0.3
    y = np.linspace(-y_span, y_span, cols)[k % cols] if cols > 1 else np.zeros(per_side)
    left = np.column_stack((-x, y))
    right = np.column_stack((x, -y))
    goals = np.concatenate((left, right)) * [-1, 1]
    starts = np.concatenate((left, right))
    starts = starts + rng.uniform(-params.jitter_m, params.jitter_m, starts.shape)
    w, h, g = params.room_width_m, params.room_height_m / 2, params.gap_m / 2
    walls = np.concatenate(
        (box_walls(-w, -h, w, h), np.array([[[0, -h], [0, -g]], [[0, g], [0, h]]], dtype=float))
    )
    return ScenarioSpec(
        name="doorway",
        walls=walls,
        starts=facing(starts, goals),
        waypoints=goals[:, None, :],
        max_speeds_mps=np.full(params.num_robots, np.inf),
        bounds=(-w, -h, w, h),
        duration_s=params.duration_s,
        episodic=True,
        free_space=box_polygon(-w, -h, w, h),
    )
