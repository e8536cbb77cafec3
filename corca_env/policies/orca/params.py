"""ORCA policy parameters: RVO2's agent settings in snake_case plus this project's additions."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from corca_env.config import from_dict, load_yaml, require


@dataclass(frozen=True)
class OrcaParams:
    """Settings of one ORCA agent (RVO2 ``RVOSimulator::addAgent`` arguments and extras).

    Attributes:
        neighbor_dist: Other robots whose centre is closer than this are considered, metres.
        max_neighbors: At most this many (the nearest) robots give a constraint.
        time_horizon: Horizon of the robot-robot velocity obstacles, seconds (see
            docs/decisions.md: 2 s is the value studied there).
        time_horizon_obst: Horizon of the wall velocity obstacles, seconds.
        radius: Disc radius ORCA plans with; ``None`` takes the robot's own bounding radius from
            the observation. ``safety_margin_m`` is added in both cases.
        safety_margin_m: Added to the ORCA radius, metres.
        max_speed: Speed limit ORCA plans with; ``None`` takes the robot's own limit.
        slowdown_dist_m: The preferred speed falls linearly to zero inside this distance of the
            goal (0 = full speed until the goal).
        perturbation_mps: Largest random nudge added to the preferred velocity to break
            symmetries, as in RVO2's examples (0 = off). Drawn from the generator seeded in
            ``reset(seed)``.
        diff_extra_radius_m: Extra ORCA radius on ``diff`` drive covering the tracking error of
            the (v, w) controller; ``None`` derives it with
            :func:`corca_env.policies.drive.tracking_error_bound`.
        route_around_walls: Steer for the goal along a route around the known wall ends once
            a wall hides it and the robot has reached that wall
            (:mod:`corca_env.policies.routing`; RVO2's obstacle example steers by a roadmap for
            the same reason); off: always straight at the goal. Where the goal is in view, as
            everywhere in a convex room, both are the same.
        route_engage_m: Routing starts when the robot is within its ORCA radius plus this of a
            wall (farther away it goes straight, as without routing).
    """

    neighbor_dist: float = 5.0
    max_neighbors: int = 10
    time_horizon: float = 2.0
    time_horizon_obst: float = 2.0
    radius: float | None = None
    safety_margin_m: float = 0.05
    max_speed: float | None = None
    slowdown_dist_m: float = 1.0
    perturbation_mps: float = 0.0
    diff_extra_radius_m: float | None = None
    route_around_walls: bool = True
    route_engage_m: float = 0.3

    def __post_init__(self) -> None:
        positive = ("neighbor_dist", "time_horizon", "time_horizon_obst")
        for name in positive:
            require(getattr(self, name) > 0, f"orca.{name}", getattr(self, name), "a value > 0")
        for name in (
            "max_neighbors", "safety_margin_m", "slowdown_dist_m", "perturbation_mps",
            "route_engage_m",
        ):  # fmt: skip
            require(getattr(self, name) >= 0, f"orca.{name}", getattr(self, name), "a value >= 0")
        for name in ("radius", "max_speed"):
            value = getattr(self, name)
            require(value is None or value > 0, f"orca.{name}", value, "null or a value > 0")
        extra = self.diff_extra_radius_m
        allowed = "null or a value >= 0"
        require(extra is None or extra >= 0, "orca.diff_extra_radius_m", extra, allowed)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> OrcaParams:
        """Build from a mapping, strictly (unknown keys and wrong types raise ``ConfigError``)."""
        return from_dict(cls, data, "orca.")

    @classmethod
    def from_yaml(cls, path: str | Path) -> OrcaParams:
        """Load from a YAML file such as ``configs/policies/orca.yaml``."""
        return cls.from_dict(load_yaml(path))
