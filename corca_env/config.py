"""Frozen configuration dataclasses and the strict YAML loader.

Every default lives once, here. YAML files and keyword overrides are merged onto these defaults by
:func:`build`, which rejects unknown keys (with the dotted path and a "did you mean" hint), wrong
types and impossible values, always naming the field, the value and what is allowed.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import re
import types
import typing
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
import yaml


class ConfigError(ValueError):
    """A configuration value or key is not allowed; the message names field, value and rule."""


def require(ok: bool, path: str, value: object, allowed: str) -> None:
    """Raise :class:`ConfigError` naming the field, the value and what is allowed unless ``ok``."""
    if not ok:
        raise ConfigError(f"{path}={value!r} is not allowed: expected {allowed}")


def require_positive(config: object, prefix: str, *names: str) -> None:
    """:func:`require` that each named field of ``config`` is > 0 (``prefix`` starts its path)."""
    for name in names:
        value = getattr(config, name)
        require(value > 0, f"{prefix}{name}", value, "a value > 0")


@dataclass(frozen=True)
class RobotConfig:
    """Pioneer 3-AT body, drive and limits (facts and sources: docs/robot.md).

    Attributes:
        length_m: Footprint length along the robot's x axis (bumpers and tyres included).
        width_m: Footprint width.
        footprint_offset_m: x of the footprint centre in the body frame, whose origin is the centre
            of rotation (Stage ``origin [-0.045 0 0 0]``).
        mass_kg: Body mass.
        drive: ``diff`` (skid-steer as differential drive, commands (v, w)) or ``omni``
            (holonomic, commands (vx, vy) in the body frame).
        max_speed_mps: Speed limit.
        max_turn_rate_dps: Turn-rate limit, degrees per second.
        max_accel_mps2: Linear acceleration bound.
        max_turn_accel_dps2: Angular acceleration bound, degrees per second squared.
    """

    length_m: float = 0.626
    width_m: float = 0.505
    footprint_offset_m: float = -0.045
    mass_kg: float = 12.0
    drive: str = "diff"
    max_speed_mps: float = 0.7
    max_turn_rate_dps: float = 100.0
    max_accel_mps2: float = 0.5
    max_turn_accel_dps2: float = 90.0

    def __post_init__(self) -> None:
        require_positive(
            self, "robot.", "length_m", "width_m", "mass_kg", "max_speed_mps", "max_turn_rate_dps",
            "max_accel_mps2", "max_turn_accel_dps2",
        )  # fmt: skip
        # Sane bodies: Chipmunk aborts the process on degenerate polygons (5e-324 m wide).
        for name, low, high in (("length_m", 0.05, 10.0), ("width_m", 0.05, 10.0)):
            value = getattr(self, name)
            require(low <= value <= high, f"robot.{name}", value, f"{low} <= {name} <= {high} m")
        require(0.1 <= self.mass_kg <= 1e4, "robot.mass_kg", self.mass_kg, "0.1 <= mass <= 1e4 kg")
        for name, high in (
            ("max_speed_mps", 20.0), ("max_turn_rate_dps", 3600.0),
            ("max_accel_mps2", 100.0), ("max_turn_accel_dps2", 36000.0),
        ):  # fmt: skip
            value = getattr(self, name)
            require(value <= high, f"robot.{name}", value, f"0 < {name} <= {high}")
        require(self.drive in ("diff", "omni"), "robot.drive", self.drive, "'diff' or 'omni'")
        require(
            abs(self.footprint_offset_m) < self.length_m / 2,
            "robot.footprint_offset_m",
            self.footprint_offset_m,
            f"|offset| < length_m / 2 = {self.length_m / 2}",
        )

    @property
    def radius_m(self) -> float:
        """Radius of the smallest disc about the centre of rotation that covers the footprint."""
        reach_x = abs(self.footprint_offset_m) + self.length_m / 2
        return math.hypot(reach_x, self.width_m / 2)


@dataclass(frozen=True)
class SimConfig:
    """Time stepping: a fixed control step split into equal physics substeps."""

    dt_s: float = 0.1
    substeps: int = 4

    def __post_init__(self) -> None:
        require(1e-4 <= self.dt_s <= 1.0, "sim.dt_s", self.dt_s, "1e-4 <= dt_s <= 1 s")
        require(1 <= self.substeps <= 1000, "sim.substeps", self.substeps, "1 <= substeps <= 1000")


@dataclass(frozen=True)
class SonarConfig:
    """The 16-transducer ring (mount poses in :mod:`corca_env.sensors.sonar`).

    Attributes:
        model: ``single_ray`` (one ray per transducer, Stage-compatible) or ``cone`` (``cone_rays``
            rays spread over ``cone_fov_deg``, nearest return).
        range_min_m: Readings below this are reported as this value (the transducer's blind zone).
        range_max_m: No echo within this range reads exactly this value.
        cone_fov_deg: Cone opening for the ``cone`` model.
        cone_rays: Rays per transducer for the ``cone`` model.
        noise_std_m: Standard deviation of additive Gaussian range noise (0 = exact).
        dropout_prob: Probability that a reading is lost and reads ``range_max_m``.
    """

    model: str = "single_ray"
    range_min_m: float = 0.1
    range_max_m: float = 5.0
    cone_fov_deg: float = 30.0
    cone_rays: int = 5
    noise_std_m: float = 0.0
    dropout_prob: float = 0.0

    def __post_init__(self) -> None:
        require(
            self.model in ("single_ray", "cone"),
            "sonar.model",
            self.model,
            "'single_ray' or 'cone'",
        )
        require(self.range_min_m >= 0, "sonar.range_min_m", self.range_min_m, "a value >= 0")
        require(
            self.range_max_m > self.range_min_m,
            "sonar.range_max_m",
            self.range_max_m,
            f"a value > range_min_m = {self.range_min_m}",
        )
        require(
            0 < self.cone_fov_deg < 180, "sonar.cone_fov_deg", self.cone_fov_deg, "0 < fov < 180"
        )
        require(self.cone_rays >= 2, "sonar.cone_rays", self.cone_rays, "an integer >= 2")
        require(self.noise_std_m >= 0, "sonar.noise_std_m", self.noise_std_m, "a value >= 0")
        require(0 <= self.dropout_prob < 1, "sonar.dropout_prob", self.dropout_prob, "0 <= p < 1")


@dataclass(frozen=True)
class TrackerConfig:
    """The sonar-only neighbour estimator (:mod:`corca_env.sensors.sonar_tracker`).

    Defaults were tuned with ``benchmarks/sonar_tracker_quality.py`` (single-ray and cone sonar,
    ORCA and C-ORCA traffic); see ``docs/sonar_tracker.md``.

    Attributes:
        max_tracks: Track slots per robot (the most neighbours one robot can report).
        wall_margin_m: A beam is a robot echo when it reads shorter than the range the known
            walls predict by more than this plus ``wall_margin_per_m`` per metre of range plus
            three sonar noise standard deviations.
        wall_margin_per_m: Range-proportional part of the wall margin.
        cluster_gap_m: Echo points of ring-adjacent beams closer than this form one cluster
            (of the echoes that no track claimed) ...
        cluster_width_m: ... as long as it stays narrower than this (a footprint's diagonal
            is 0.80 m), so that a clump of robots splits into several.
        center_offset_m: The disc centre is placed this far behind a cluster's echo centroid,
            along the beam: the measured median depth of a Pioneer's centre of rotation behind
            the point a beam hits.
        sigma_along_m: Measurement standard deviation along the beam (face depth spread).
        sigma_across_m: Measurement standard deviation across the beam for a one-beam cluster
            (where on the footprint's width the ray struck), divided by sqrt(beams).
        cone_across_gain: ``cone`` model only: adds ``gain * range * tan(half fov)`` across the
            beam (the echo can come from anywhere in the cone).
        accel_std_mps2: White-acceleration process noise of the constant-velocity filter.
        init_speed_std_mps: Velocity standard deviation of a new track.
        gate_chi2: Mahalanobis gate (squared) for pairing a cluster with a track.
        gate_max_m: Euclidean gate on top of the Mahalanobis one.
        spawn_exclusion_m: An unpaired cluster this close to an existing track starts no track
            (a second face of the same robot).
        confirm_hits: A tentative track is confirmed after this many paired steps ...
        confirm_window: ... among its last ``confirm_window`` steps.
        tentative_max_miss_steps: A tentative track unpaired for more steps is deleted.
        coast_max_steps: A confirmed track unpaired for more steps is deleted (beam gaps).
        coast_speed_decay_s: While a track coasts its velocity relaxes to rest with this time
            constant (robots that vanish into a beam gap or behind another mostly stop).
        coast_accel_std_mps2: Process noise while coasting (the memory's drift).
        max_position_std_m: A track whose position standard deviation exceeds this is deleted.
        negative_core_shrink_m: Negative information uses a disc of the footprint's inscribed
            radius (about the centre of rotation) less this: any beam through it must echo.
        negative_margin_m: A beam contradicts a track when it reads longer than where it enters
            the track's core disc by more than this.
        push_std_m: A paired track whose core a free beam crosses is pushed out of the beam by a
            one-dimensional update with this standard deviation.
        negative_kill_steps: An unpaired track contradicted on this many consecutive steps is
            deleted (a tentative one on the first).
        merge_m: Of two tracks closer than this, the younger is deleted.
        max_speed_mps: Estimated speeds are capped at this.
        radius_std_gain: Reported radius = robot radius + gain * position std (largest axis) ...
        radius_inflation_max_m: ... capped at this inflation.
        near_m: Within this centre distance a miss is worse than a ghost: tentative tracks are
            reported too, and a confirmed track may coast for ``near_coast_max_steps``.
        near_ahead_m: Tentative tracks within ``ahead_half_angle_deg`` of the heading are
            reported out to this centre distance (where a robot coming head-on is first
            echoed, before it is confirmed); below ``near_m`` it changes nothing.
        ahead_half_angle_deg: Half-angle of that sector about the heading.
        cone_overlap_tol_m: ``cone`` model only: a ring neighbour whose cone overlaps a beam's
            and reads the same range within this sees the same object (it lies in the
            overlap); one reading longer sees nothing there (it lies outside). Narrows each
            echo's bearing (0 = the beam axis, the whole cone).
        gap_push_m: A confirmed track within this distance that no beam sees is pushed out of
            the free beams into the gaps (where a hidden robot must be) rather than deleted
            for them (0 = never).
        near_coast_max_steps: Steps a confirmed track within ``near_m`` may coast unpaired
            (parked robots in a beam gap); ``coast_max_steps`` if larger.
        tentative_inflation_m: Extra radius of a reported tentative track.
        velocity_deadband_std: A track whose speed is within this many standard deviations
            of rest, the velocity estimate's along its own direction, is reported standing
            (0 = always the filter's velocity): a standing robot's velocity is then not its
            estimate's noise, while a robot coming down a beam, whose range rate is soon known,
            is reported moving even though its velocity across the beams is not yet.
        edge_entry_m: ``single_ray`` only: when a beam starts hitting a tracked robot, its
            footprint's edge is on that beam's line and its centre this far from it, on the
            side of the beams that hit it before (beam-to-beam transit). The default is the
            Pioneer footprint's front about the centre of rotation: a diff-drive robot
            crosses a beam nose first.
        edge_exit_m: ... and when a beam that hit it passes it by, its centre is this far past
            that beam's line, in the direction it went (default: the footprint's rear).
        edge_std_m: Standard deviation of those transit updates across the beam (0 = none).
        edge_min_move_m: A track that no other beam hits gets a transit update only if it moved
            across the beam, relative to the beam's own sweep, by more than this in the step
            (else the side it came from or went to is unknown).
        transit_sigma_across_m: ``sigma_across_m`` in place of that one while the transits
            are on (``single_ray`` and ``edge_std_m > 0``): the beam that a robot crossing the
            beams enters must pass the gate of its track, which lags on the old beam's axis.
        report_coast_max_steps: A confirmed track unpaired for more steps than this is kept
            (it may pair again) but no longer reported ...
        report_coast_near_m: ... unless it lies within this distance (where a missed
            neighbour costs more than a ghost).
    """

    max_tracks: int = 12
    wall_margin_m: float = 0.1
    wall_margin_per_m: float = 0.02
    cluster_gap_m: float = 0.5
    cluster_width_m: float = 0.7
    center_offset_m: float = 0.24
    sigma_along_m: float = 0.1
    sigma_across_m: float = 0.18
    cone_across_gain: float = 0.5
    accel_std_mps2: float = 0.5
    init_speed_std_mps: float = 0.5
    gate_chi2: float = 9.21
    gate_max_m: float = 1.0
    spawn_exclusion_m: float = 0.8
    confirm_hits: int = 3
    confirm_window: int = 5
    tentative_max_miss_steps: int = 2
    coast_max_steps: int = 20
    coast_speed_decay_s: float = 2.0
    coast_accel_std_mps2: float = 0.2
    max_position_std_m: float = 0.75
    negative_core_shrink_m: float = 0.05
    negative_margin_m: float = 0.1
    push_std_m: float = 0.1
    negative_kill_steps: int = 2
    merge_m: float = 0.5
    max_speed_mps: float = 1.0
    radius_std_gain: float = 1.0
    radius_inflation_max_m: float = 0.2
    near_m: float = 1.5
    near_ahead_m: float = 2.0
    ahead_half_angle_deg: float = 30.0
    near_coast_max_steps: int = 50
    tentative_inflation_m: float = 0.1
    velocity_deadband_std: float = 0.75
    gap_push_m: float = 0.0
    cone_overlap_tol_m: float = 0.15
    edge_entry_m: float = 0.27
    edge_exit_m: float = 0.36
    edge_std_m: float = 0.06
    edge_min_move_m: float = 0.01
    transit_sigma_across_m: float = 0.25
    report_coast_max_steps: int = 5
    report_coast_near_m: float = 2.0

    def __post_init__(self) -> None:
        prefix = "perception.tracker."
        require_positive(
            self, prefix, "max_tracks", "cluster_gap_m", "cluster_width_m", "sigma_along_m",
            "sigma_across_m", "accel_std_mps2", "init_speed_std_mps", "gate_chi2", "gate_max_m",
            "confirm_hits", "confirm_window", "coast_max_steps", "coast_speed_decay_s",
            "coast_accel_std_mps2", "max_position_std_m", "push_std_m", "negative_kill_steps",
            "max_speed_mps", "transit_sigma_across_m",
        )  # fmt: skip
        for name in (
            "wall_margin_m", "wall_margin_per_m", "center_offset_m", "cone_across_gain",
            "spawn_exclusion_m", "tentative_max_miss_steps", "negative_core_shrink_m",
            "negative_margin_m", "merge_m", "radius_std_gain", "radius_inflation_max_m", "near_m",
            "near_ahead_m", "near_coast_max_steps", "tentative_inflation_m",
            "velocity_deadband_std", "gap_push_m", "cone_overlap_tol_m", "edge_entry_m",
            "edge_exit_m", "edge_std_m", "edge_min_move_m", "report_coast_max_steps",
            "report_coast_near_m", "ahead_half_angle_deg",
        ):  # fmt: skip
            value = getattr(self, name)
            require(value >= 0, f"{prefix}{name}", value, "a value >= 0")
        require(
            self.ahead_half_angle_deg <= 90,
            f"{prefix}ahead_half_angle_deg",
            self.ahead_half_angle_deg,
            "an angle <= 90 degrees",
        )
        require(self.max_tracks <= 64, f"{prefix}max_tracks", self.max_tracks, "an integer <= 64")
        require(
            self.confirm_window <= 62,
            f"{prefix}confirm_window",
            self.confirm_window,
            "an integer <= 62 (a bit mask holds the history)",
        )
        require(
            self.confirm_hits <= self.confirm_window,
            f"{prefix}confirm_hits",
            self.confirm_hits,
            f"an integer <= confirm_window = {self.confirm_window}",
        )


PERCEPTION_MODELS = ("exact", "sonar")


@dataclass(frozen=True)
class PerceptionConfig:
    """Perceived neighbours: the standard ORCA sensing assumption, optionally noisy.

    Attributes:
        range_m: Other robots whose centre is within this distance are perceived.
        line_of_sight: Only perceive robots whose centre is not hidden behind a wall.
        position_noise_std_m: Gaussian noise on each perceived relative position component.
        velocity_noise_std_mps: Gaussian noise on each perceived velocity component.
        wall_range_m: Wall segments closer than this are reported in the structured observation.
        model: ``exact`` (the simulator's state, the standard ORCA assumption) or ``sonar``
            (each robot's own :class:`corca_env.sensors.sonar_tracker.SonarTracker`).
        tracker: Parameters of the ``sonar`` model's estimator.
    """

    range_m: float = 5.0
    line_of_sight: bool = False
    position_noise_std_m: float = 0.0
    velocity_noise_std_mps: float = 0.0
    wall_range_m: float = 5.0
    model: str = "exact"
    tracker: TrackerConfig = field(default_factory=TrackerConfig)

    def __post_init__(self) -> None:
        if self.model not in PERCEPTION_MODELS:
            raise unknown_choice_error("perception.model", self.model, list(PERCEPTION_MODELS))
        require(self.range_m > 0, "perception.range_m", self.range_m, "a value > 0")
        require(self.wall_range_m > 0, "perception.wall_range_m", self.wall_range_m, "> 0")
        for name in ("position_noise_std_m", "velocity_noise_std_mps"):
            value = getattr(self, name)
            require(value >= 0, f"perception.{name}", value, "a value >= 0")


@dataclass(frozen=True)
class ObservationConfig:
    """What the flat RL observation vector holds (always: sonar, goal, own velocity).

    Attributes:
        neighbors: Number of nearest perceived neighbours encoded (0 = sonar-only observation).
        frame_stack: Number of consecutive frames concatenated (1 = no stacking).
    """

    neighbors: int = 0
    frame_stack: int = 1

    def __post_init__(self) -> None:
        require(self.neighbors >= 0, "observation.neighbors", self.neighbors, "an integer >= 0")
        require(self.frame_stack >= 1, "observation.frame_stack", self.frame_stack, ">= 1")


@dataclass(frozen=True)
class RewardConfig:
    """Weights of the named reward terms (each reported in ``info["reward_terms"]``) and geometry.

    Attributes:
        progress: Per metre of progress toward the current goal.
        arrival: Once, on reaching a goal.
        collision: Per new contact this step (robot or wall); use a negative weight.
        time: Per control step; a negative weight rewards finishing quickly.
        halt: Per control step while the robot is halted (deadlock monitor); negative.
        passing: Per control step, the passing-side norm of left-hand traffic (0 = off): +1 per
            oncoming robot (ahead, facing this one) on the own right, -1 on the left, each scaled
            by its lateral offset (full at ``passing_lane_m``) and nearness (0 at
            ``passing_range_m``).
            A traffic-rule shaping term in the manner of socially aware RL (Chen et al., 2017).
        clearance: Per control step while the robot's nearest sonar echo (robot or wall) is
            nearer than ``clearance_m`` (0 = off): ``1 - range / clearance_m``; use a negative
            weight. A dense warning ahead of the sparse collision term.
        touching: Per control step while the robot touches another robot (0 = off); use a
            negative weight. ``collision`` charges a contact once, however long it lasts; this
            charges every step of it, so that pressing on is not cheaper than letting go.
        passing_range_m: Oncoming robots farther than this do not count.
        passing_lane_m: Lateral offset at which the passing term is full.
        clearance_m: Echoes nearer than this count for the clearance term.
    """

    progress: float = 1.0
    arrival: float = 10.0
    collision: float = -5.0
    time: float = -0.01
    halt: float = -0.05
    passing: float = 0.0
    passing_range_m: float = 2.0
    passing_lane_m: float = 0.5
    clearance: float = 0.0
    clearance_m: float = 0.25
    touching: float = 0.0

    def __post_init__(self) -> None:
        require_positive(self, "reward.", "passing_range_m", "passing_lane_m", "clearance_m")


@dataclass(frozen=True)
class MonitorConfig:
    """Deadlock-monitor and episode-metric thresholds (definitions in :mod:`corca_env.metrics`).

    The defaults are chosen against the C-ORCA paper's Table 1 (Pioneer 3-AT, 0.7 m/s top speed,
    0.2 m/s slowest non-halt speed) and this project's 0.1 s control step.

    Attributes:
        v_halt_mps: A robot is slow below this speed. 0.05 m/s is a quarter of the paper's slowest
            non-halt speed (0.2 m/s), so cruising never reads as halted, yet above the residual
            speed of a robot that a contact or a skid leaves drifting.
        w_halt_radps: A slow robot must also turn slower than this: a differential-drive robot
            turning in place is manoeuvring, not halted. At 0.2 rad/s the Pioneer's wheels
            (0.25 m from its centre) roll at 0.05 m/s, i.e. at ``v_halt_mps``, so turning and
            driving count as motion from the same wheel speed; it is about a ninth of the
            100 deg/s turn-rate limit, above the residual spin a glancing contact leaves.
        t_halt_s: It is halted once slow for this long (consecutive control steps, each counted as
            ``dt_s``) while active and away from its goal. 1 s is ten steps: far longer than the
            0.2 s a robot at 0.5 m/s^2 needs to cross the slow band when it reverses, short
            enough to catch the brief yields that are the paper's "single halts".
        pcs_horizon_s: Potentially-colliding-set horizon: a robot's zone is a disc of radius
            ``radius + max_speed * pcs_horizon_s``. With 0.5 s two halted Pioneers (radius
            0.44 m) are "at one location" when their bodies are less than 0.7 m apart: each could
            close half the gap within half a second of restarting, i.e. they block each other.
        t_deadlock_s: An overlapping halt cluster that lasts this long with no member making
            progress is a deadlock. 10 s is about three times the time two robots need to pass
            each other at the paper's mean speed (zone diameter 1.6 m at 0.5 m/s), so a yield
            that is resolving is not called a deadlock.
        progress_eps_m: Getting this much closer to one's goal counts as progress (and restarts the
            deadlock clock of the robot's cluster). 0.2 m is four seconds of creeping at just
            under ``v_halt_mps``: more than positional jitter, less than a robot's half-width.
        stuck_speed_mps: Navground's stuck threshold: a robot is stuck while active, its task is
            unfinished and its speed is below this (navground treats a numerically zero twist,
            1e-6, as not moving).
        speed_bin_mps: Width of the speed-histogram bins, from 0 up to the fleet's top speed
            (the last bin also holds any overshoot). 0.05 m/s gives 14 bins for 0.7 m/s.
    """

    v_halt_mps: float = 0.05
    w_halt_radps: float = 0.2
    t_halt_s: float = 1.0
    pcs_horizon_s: float = 0.5
    t_deadlock_s: float = 10.0
    progress_eps_m: float = 0.2
    stuck_speed_mps: float = 1e-6
    speed_bin_mps: float = 0.05

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            require(0 < value <= 1e7, f"monitor.{f.name}", value, "0 < value <= 1e7")


@dataclass(frozen=True)
class ScenarioConfig:
    """A scenario by registered name plus its parameters (validated by the scenario's builder)."""

    name: str = "antipodal"
    params: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class EnvConfig:
    """Everything that defines an environment instance.

    Attributes:
        scenario: Layout, starts, goals and schedule.
        robot: Body, drive and limits, shared by all robots (scenarios may lower per-robot speeds).
        sim: Control step and physics substeps.
        sonar: Sonar ring model.
        perception: Perceived-neighbour model.
        observation: Flat RL observation layout.
        reward: Reward-term weights.
        monitor: Deadlock-monitor thresholds.
        finish_mode: ``park`` (arrived robots stay as obstacles, frozen; all agents end
            together), ``hold`` (as ``park``, but an arrived robot keeps being driven by its
            policy towards its goal, so it can give way and return, as an RVO2 agent at its
            goal does; it counts as arrived once), ``remove`` (per-agent termination) or
            ``roam`` (next waypoint on arrival).
        goal_tolerance_m: A robot whose centre is this close to its goal has arrived.
        duration_s: Episode length before truncation; ``None`` takes the scenario's.
        max_cycles: Truncate after this many control steps instead (PettingZoo's convention);
            ``None`` uses the duration.
        render_fps: Frames per second of ``human`` rendering and of videos.
    """

    scenario: ScenarioConfig = field(default_factory=ScenarioConfig)
    robot: RobotConfig = field(default_factory=RobotConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    sonar: SonarConfig = field(default_factory=SonarConfig)
    perception: PerceptionConfig = field(default_factory=PerceptionConfig)
    observation: ObservationConfig = field(default_factory=ObservationConfig)
    reward: RewardConfig = field(default_factory=RewardConfig)
    monitor: MonitorConfig = field(default_factory=MonitorConfig)
    finish_mode: str = "park"
    goal_tolerance_m: float = 0.3
    duration_s: float | None = None
    max_cycles: int | None = None
    render_fps: int = 10

    def __post_init__(self) -> None:
        require(
            self.finish_mode in ("park", "hold", "remove", "roam"),
            "finish_mode",
            self.finish_mode,
            "'park', 'hold', 'remove' or 'roam'",
        )
        require(self.goal_tolerance_m > 0, "goal_tolerance_m", self.goal_tolerance_m, "> 0")
        if self.duration_s is not None:
            require(
                0 < self.duration_s <= MAX_DURATION_S,
                "duration_s",
                self.duration_s,
                f"0 < duration_s <= {MAX_DURATION_S:g} s, or null",
            )
        if self.max_cycles is not None:
            require(
                1 <= self.max_cycles <= MAX_CYCLES,
                "max_cycles",
                self.max_cycles,
                f"an integer 1 ... {MAX_CYCLES}, or null",
            )
        require(0 < self.render_fps <= 1000, "render_fps", self.render_fps, "an integer 1 ... 1000")
        self._check_tunnelling()

    def _check_tunnelling(self) -> None:
        """Refuse steps so long that robots pass through walls or each other between substeps.

        Chipmunk tests overlaps at the end of each substep. Walls are segments of no thickness,
        so a robot is stopped only if some substep ends with it overlapping the wall, and pushed
        back the right way only if it is then less than half across. Two robots closing at
        twice the top speed must likewise not overlap by more than half the body. The fastest
        point of a body (centre speed plus turn rate x reach) may therefore travel at most
        ``min(length_m, width_m) / 4`` per substep: ``2 x travel <= min / 2``. At the defaults
        that is 0.037 m of 0.126 m.
        """
        robot, sim = self.robot, self.sim
        point_speed = robot.max_speed_mps + math.radians(robot.max_turn_rate_dps) * robot.radius_m
        travel = point_speed * sim.dt_s / sim.substeps
        allowed = min(robot.length_m, robot.width_m) / 4
        if travel > allowed:
            need = math.ceil(point_speed * sim.dt_s / allowed)
            raise ConfigError(
                f"sim.dt_s={sim.dt_s!r} with sim.substeps={sim.substeps} and "
                f"robot.max_speed_mps={robot.max_speed_mps!r} is not allowed: a robot's fastest "
                f"point moves {travel:.3f} m per substep, expected <= min(length_m, width_m) / 4 "
                f"= {allowed:.3f} m (else it tunnels through walls): raise substeps to >= {need}, "
                "or lower dt_s or the speed limits"
            )


MAX_DURATION_S = 1e7
"""Longest episode, about 116 simulated days (longer ones overflow step counters)."""
MAX_CYCLES = 10**9
"""Most control steps of an episode."""

T = TypeVar("T")


def _is_integer(value: object) -> bool:
    """Python or numpy integers; never bools (``True`` is an ``int`` in Python)."""
    return isinstance(value, int | np.integer) and not isinstance(value, bool | np.bool_)


def _is_real(value: object) -> bool:
    """Python or numpy integers and floats; never bools, strings or bytes."""
    return _is_integer(value) or isinstance(value, float | np.floating)


def _short(value: object) -> str:
    """``repr`` of a value cut to a readable length (a 400-digit integer is not a message)."""
    text = repr(value)
    return text if len(text) <= 60 else f"{text[:40]}...({len(text)} characters)"


def _coerce(tp: Any, value: Any, path: str) -> Any:
    """Check ``value`` against the annotation ``tp``; convert int -> float and dict -> dataclass."""
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = typing.get_args(tp)
        if value is None and type(None) in args:
            return None
        inner = [a for a in args if a is not type(None)]
        return _coerce(inner[0], value, path)
    if dataclasses.is_dataclass(tp) and isinstance(tp, type):
        if isinstance(value, tp):
            return value
        if not isinstance(value, Mapping):
            raise ConfigError(f"{path}={value!r} is not allowed: expected a mapping of fields")
        return from_dict(tp, value, f"{path}.")
    if tp is float:
        if not _is_real(value):
            raise ConfigError(
                f"{path}={_short(value)} is not allowed: expected a number (int or float; not a "
                f"string, bytes or bool)"
            )
        try:
            number = float(value)
        except OverflowError:
            number = math.inf
        if not math.isfinite(number):
            raise ConfigError(f"{path}={_short(value)} is not allowed: expected a finite number")
        return number + 0.0  # -0.0 is 0.0: a sign on zero is no rule's business
    if tp is int:
        if not _is_integer(value):
            raise ConfigError(
                f"{path}={_short(value)} is not allowed: expected an integer (not a float, "
                f"string, bytes or bool)"
            )
        return int(value)
    if tp is bool:
        if not isinstance(value, bool | np.bool_):
            raise ConfigError(f"{path}={_short(value)} is not allowed: expected true or false")
        return bool(value)
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(f"{path}={_short(value)} is not allowed: expected a string")
        return value
    if origin is not None and issubclass(origin, Mapping):
        if not isinstance(value, Mapping):
            raise ConfigError(f"{path}={value!r} is not allowed: expected a mapping")
        return dict(value)
    if origin is tuple:
        if not isinstance(value, list | tuple):
            raise ConfigError(f"{path}={value!r} is not allowed: expected a list")
        item = typing.get_args(tp)[0]
        return tuple(_coerce(item, v, f"{path}[{i}]") for i, v in enumerate(value))
    return value


def unknown_key_error(key: str, allowed: list[str], path: str) -> ConfigError:
    """Build the error for an unknown key, with a "did you mean" hint when one is close."""
    close = difflib.get_close_matches(key, allowed, n=1)
    hint = f"; did you mean '{close[0]}'?" if close else ""
    return ConfigError(f"unknown key '{path}{key}'{hint} (allowed: {', '.join(sorted(allowed))})")


def unknown_choice_error(path: str, value: str, allowed: list[str]) -> ConfigError:
    """Build the error for a name that is not one of ``allowed``, with a "did you mean" hint."""
    close = difflib.get_close_matches(value, allowed, n=1)
    hint = f"; did you mean '{close[0]}'?" if close else ""
    return ConfigError(
        f"{path}={value!r} is not allowed{hint} (expected one of: {', '.join(sorted(allowed))})"
    )


def from_dict(cls: type[T], data: Mapping[str, Any], path: str = "") -> T:
    """Build the frozen dataclass ``cls`` from a mapping, strictly.

    Args:
        cls: A dataclass type.
        data: Field values; missing fields take their defaults.
        path: Dotted prefix used in error messages (``"robot."``).

    Raises:
        ConfigError: On unknown keys, wrong types or values the dataclass rejects.
    """
    if not isinstance(data, Mapping):
        raise ConfigError(f"{path.rstrip('.') or 'config'}={data!r}: expected a mapping")
    hints = typing.get_type_hints(cls)
    names = [f.name for f in dataclasses.fields(cls)]  # type: ignore[arg-type]
    kwargs: dict[str, Any] = {}
    for key, value in data.items():
        if key not in names:
            raise unknown_key_error(str(key), names, path)
        kwargs[key] = _coerce(hints[key], value, f"{path}{key}")
    try:
        return cls(**kwargs)
    except ConfigError as err:
        if path and not str(err).startswith(path):
            raise ConfigError(f"{path}{err}") from None
        raise


def deep_merge(base: Mapping[str, Any], override: Mapping[str, Any]) -> dict[str, Any]:
    """Return ``base`` with ``override`` merged in recursively (override wins)."""
    merged = dict(base)
    for key, value in override.items():
        if isinstance(value, Mapping) and isinstance(merged.get(key), Mapping):
            merged[key] = deep_merge(merged[key], value)
        else:
            merged[key] = value
    return merged


def to_dict(config: object) -> dict[str, Any]:
    """Plain-data view of a config dataclass, for saving the resolved config of a run."""
    return _plain(dataclasses.asdict(config))  # type: ignore[call-overload]


def _plain(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value


def configs_dir() -> Path:
    """Folder of the shipped YAML configs (inside the wheel, or the repository's ``configs/``)."""
    packaged = Path(__file__).resolve().parent / "configs"
    if packaged.is_dir():
        return packaged
    return Path(__file__).resolve().parent.parent / "configs"


class _YamlLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that also reads ``1e-4`` and ``3E5`` as floats (YAML 1.2, not 1.1)."""


_YamlLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def _mapping_without_duplicates(loader: _YamlLoader, node: yaml.MappingNode) -> dict[Any, Any]:
    """Construct a mapping, refusing a key given twice (YAML would silently keep the last)."""
    seen: dict[Any, int] = {}
    for key_node, _ in node.value:
        if key_node.tag == "tag:yaml.org,2002:merge":
            continue  # keys merged in with ``<<`` may be overridden: that is what merging is for
        key = loader.construct_object(key_node, deep=True)
        line = key_node.start_mark.line + 1
        try:
            duplicate = key in seen
        except TypeError:
            raise ConfigError(
                f"line {line}: key {key!r} is not allowed: expected a scalar"
            ) from None
        if duplicate:
            raise ConfigError(
                f"duplicate key {key!r} on line {line} (first given on line {seen[key]}): "
                "each key may appear once per mapping"
            )
        seen[key] = line
    loader.flatten_mapping(node)
    return loader.construct_mapping(node, deep=True)


_YamlLoader.add_constructor(
    yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG,
    _mapping_without_duplicates,
)


def parse_yaml(text: str) -> Any:
    """A YAML document or scalar (``--set`` values, config files), floats read as in YAML 1.2."""
    return yaml.load(text, Loader=_YamlLoader)


def load_yaml(path: str | Path) -> dict[str, Any]:
    """Read a YAML mapping; an empty file is an empty mapping.

    Raises:
        ConfigError: On invalid YAML, a key given twice in one mapping (with its line) or a
            top level that is not a mapping, naming the file.
    """
    with open(path, encoding="utf-8") as stream:
        text = stream.read()
    try:
        data = parse_yaml(text)
    except ConfigError as err:
        raise ConfigError(f"{path}: {err}") from None
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(err, "problem", None) or str(err).splitlines()[0]
        raise ConfigError(f"{path}: not valid YAML{where}: {problem}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping at the top level, got {type(data).__name__}")
    return data
