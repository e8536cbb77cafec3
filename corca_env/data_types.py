"""Plain data passed between layers: what a robot observes, and what a step records.

Arrays are numpy ``float64`` unless stated; vectors name their frame (``_world``, ``_body``).
These types import nothing from the simulator so that policies and metrics stay framework-free.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np

T = TypeVar("T")


def fast_frozen(cls: type[T], **fields: Any) -> T:
    """An instance of the frozen dataclass ``cls`` from all its fields, in one dict update.

    The generated ``__init__`` of a frozen dataclass sets each field through
    ``object.__setattr__``; for the per-step records and batches that is most of their cost.
    The result is the same object (same fields, still frozen); every field must be given.
    """
    instance = object.__new__(cls)
    instance.__dict__.update(fields)
    return instance


def read_only(values: np.ndarray) -> np.ndarray:
    """``values`` (an array no one else writes) marked read-only, so that it can be shared.

    The core keeps state that changes only now and then (goals, parked and live flags) as
    read-only arrays it replaces instead of changing in place; each step's records and
    results then hold them without a copy.
    """
    values.flags.writeable = False
    return values


NEIGHBOR_FIELDS = ("rel_px", "rel_py", "vx", "vy", "radius")
"""Columns of :attr:`RobotObservation.neighbors`: relative position and velocity, world frame."""


@dataclass(frozen=True)
class RobotObservation:
    """Everything one robot knows at a control step, in structured form, for scripted policies.

    A policy acting on this sees its own state (odometry), its goal, its sonar and what its
    perception reports about nearby robots and walls; never another robot's private state.

    Attributes:
        time_s: Simulated time.
        position_world: Own centre of rotation, metres.
        heading_rad: Own heading, CCW from the world x axis.
        velocity_world: Own velocity, m/s.
        turn_rate_radps: Own angular velocity, rad/s.
        goal_world: Current goal, metres.
        at_goal: Whether the robot is within the goal tolerance.
        sonar_ranges_m: Range of each transducer, in ring order (shape ``(16,)``).
        sonar_mounts_body: Where each transducer sits on the own body and where it points,
            ``(16, 3)`` rows ``(x_m, y_m, heading_rad)`` in the body frame, ring order: a
            range and its row give the echo's point (fixed facts of the robot, like its
            footprint).
        neighbors: Perceived robots, shape ``(k, 5)`` with :data:`NEIGHBOR_FIELDS` columns, nearest
            first; relative position and velocity are in the world frame.
        walls: Known wall segments near the robot, shape ``(m, 2, 2)`` (endpoints, world frame).
        radius_m: Own bounding-disc radius about the centre of rotation.
        footprint_body_m: Own footprint box ``(x_min, x_max, y_min, y_max)`` in the body frame
            (origin at the centre of rotation, x forward).
        max_speed_mps: Own speed limit.
        max_turn_rate_radps: Own turn-rate limit.
        max_accel_mps2: Own linear acceleration bound.
        max_turn_accel_radps2: Own angular acceleration bound.
        drive: ``diff`` or ``omni``.
        dt_s: Control step.
        flat: The same observation as the env's flat RL vector (frames stacked), so that learned
            policies act on exactly what they were trained on; ``None`` where no env made it.
    """

    time_s: float
    position_world: np.ndarray
    heading_rad: float
    velocity_world: np.ndarray
    turn_rate_radps: float
    goal_world: np.ndarray
    at_goal: bool
    sonar_ranges_m: np.ndarray
    sonar_mounts_body: np.ndarray
    neighbors: np.ndarray
    walls: np.ndarray
    radius_m: float
    footprint_body_m: np.ndarray
    max_speed_mps: float
    max_turn_rate_radps: float
    max_accel_mps2: float
    max_turn_accel_radps2: float
    drive: str
    dt_s: float
    flat: np.ndarray | None = None


@dataclass(frozen=True)
class ObservationBatch:
    """The structured observations of several robots, stacked: row ``i`` is robot ``agents[i]``'s.

    Batched policies compute every row from that row alone, exactly as the per-robot policy
    would from :meth:`row`; stacking only saves the per-robot Python overhead.

    Attributes:
        agents: Agent names, one per row.
        time_s: Simulated time.
        positions_world: ``(n, 2)``.
        headings_rad: ``(n,)``.
        velocities_world: ``(n, 2)``.
        turn_rates_radps: ``(n,)``.
        goals_world: ``(n, 2)``.
        at_goal: ``(n,)`` bool.
        sonar_ranges_m: ``(n, 16)``.
        sonar_mounts_body: ``(16, 3)`` the transducers' body-frame poses, as
            :attr:`RobotObservation.sonar_mounts_body` (the robots share one ring).
        neighbors: ``(n, K, 5)`` perceived neighbours (:data:`NEIGHBOR_FIELDS`), nearest first,
            zero-padded past ``neighbor_counts``.
        neighbor_counts: ``(n,)``.
        walls: ``(W, 2, 2)`` the known wall map.
        walls_near: ``(n, W)`` bool: the walls within each robot's wall range.
        radii_m: ``(n,)``.
        footprints_body_m: ``(n, 4)`` footprint boxes, as :attr:`RobotObservation.footprint_body_m`.
        max_speeds_mps: ``(n,)``.
        max_turn_rates_radps: ``(n,)``.
        max_accels_mps2: ``(n,)``.
        max_turn_accels_radps2: ``(n,)``.
        drive: ``diff`` or ``omni``.
        dt_s: Control step.
        flat: ``(n, F)`` the flat RL vectors.
    """

    agents: tuple[str, ...]
    time_s: float
    positions_world: np.ndarray
    headings_rad: np.ndarray
    velocities_world: np.ndarray
    turn_rates_radps: np.ndarray
    goals_world: np.ndarray
    at_goal: np.ndarray
    sonar_ranges_m: np.ndarray
    sonar_mounts_body: np.ndarray
    neighbors: np.ndarray
    neighbor_counts: np.ndarray
    walls: np.ndarray
    walls_near: np.ndarray
    radii_m: np.ndarray
    footprints_body_m: np.ndarray
    max_speeds_mps: np.ndarray
    max_turn_rates_radps: np.ndarray
    max_accels_mps2: np.ndarray
    max_turn_accels_radps2: np.ndarray
    drive: str
    dt_s: float
    flat: np.ndarray

    @classmethod
    def of(cls, observation: RobotObservation, agent: str = "self") -> ObservationBatch:
        """A team of one: ``observation`` as a one-row batch (its walls are all near it).

        A policy written for batches thus computes for one robot exactly what it computes for
        that robot's row of a team.
        """
        o = observation
        neighbors = np.asarray(o.neighbors, dtype=np.float64).reshape(1, -1, 5)
        walls = np.asarray(o.walls, dtype=np.float64).reshape(-1, 2, 2)
        flat = np.zeros((1, 0)) if o.flat is None else np.asarray(o.flat).reshape(1, -1)
        return cls(
            agents=(agent,),
            time_s=o.time_s,
            positions_world=np.asarray(o.position_world, dtype=np.float64).reshape(1, 2),
            headings_rad=np.array([o.heading_rad], dtype=np.float64),
            velocities_world=np.asarray(o.velocity_world, dtype=np.float64).reshape(1, 2),
            turn_rates_radps=np.array([o.turn_rate_radps], dtype=np.float64),
            goals_world=np.asarray(o.goal_world, dtype=np.float64).reshape(1, 2),
            at_goal=np.array([o.at_goal]),
            sonar_ranges_m=np.asarray(o.sonar_ranges_m).reshape(1, -1),
            sonar_mounts_body=np.asarray(o.sonar_mounts_body, dtype=np.float64).reshape(-1, 3),
            neighbors=neighbors,
            neighbor_counts=np.array([neighbors.shape[1]], dtype=np.int64),
            walls=walls,
            walls_near=np.ones((1, len(walls)), dtype=bool),
            radii_m=np.array([o.radius_m], dtype=np.float64),
            footprints_body_m=np.asarray(o.footprint_body_m, dtype=np.float64).reshape(1, 4),
            max_speeds_mps=np.array([o.max_speed_mps], dtype=np.float64),
            max_turn_rates_radps=np.array([o.max_turn_rate_radps], dtype=np.float64),
            max_accels_mps2=np.array([o.max_accel_mps2], dtype=np.float64),
            max_turn_accels_radps2=np.array([o.max_turn_accel_radps2], dtype=np.float64),
            drive=o.drive,
            dt_s=o.dt_s,
            flat=flat,
        )

    def row(self, i: int) -> RobotObservation:
        """Row ``i`` as the robot's own :class:`RobotObservation`."""
        return RobotObservation(
            time_s=self.time_s,
            position_world=self.positions_world[i],
            heading_rad=float(self.headings_rad[i]),
            velocity_world=self.velocities_world[i],
            turn_rate_radps=float(self.turn_rates_radps[i]),
            goal_world=self.goals_world[i],
            at_goal=bool(self.at_goal[i]),
            sonar_ranges_m=self.sonar_ranges_m[i],
            sonar_mounts_body=self.sonar_mounts_body,
            neighbors=self.neighbors[i, : self.neighbor_counts[i]],
            walls=self.walls[self.walls_near[i]],
            radius_m=float(self.radii_m[i]),
            footprint_body_m=self.footprints_body_m[i],
            max_speed_mps=float(self.max_speeds_mps[i]),
            max_turn_rate_radps=float(self.max_turn_rates_radps[i]),
            max_accel_mps2=float(self.max_accels_mps2[i]),
            max_turn_accel_radps2=float(self.max_turn_accels_radps2[i]),
            drive=self.drive,
            dt_s=self.dt_s,
            flat=self.flat[i],
        )


@dataclass(frozen=True)
class EpisodeSetup:
    """Static facts of an episode that the metrics need (one entry per robot).

    Attributes:
        dt_s: Control step.
        radii_m: Bounding-disc radius of each robot, shape ``(N,)``.
        max_speeds_mps: Speed limit of each robot, shape ``(N,)``.
        starts_world: Start positions, shape ``(N, 2)``.
        episodic: True when each robot has one goal (success rate is defined), False for roaming.
    """

    dt_s: float
    radii_m: np.ndarray
    max_speeds_mps: np.ndarray
    starts_world: np.ndarray
    episodic: bool


@dataclass(frozen=True)
class StepRecord:
    """The world after one control step, as the metrics see it (also one line of an episode log).

    Attributes:
        time_s: Simulated time at the end of the step.
        positions_world: Robot centres, shape ``(N, 2)``.
        velocities_world: Robot velocities, shape ``(N, 2)``.
        turn_rates_radps: Robot angular velocities, CCW positive, shape ``(N,)``; the monitor needs
            them because a differential-drive robot turning in place has no linear speed.
        goals_world: Current goal of each robot, shape ``(N, 2)``.
        at_goal: Robot is at its (final) goal and waiting there, shape ``(N,)``.
        active: Robot still takes part (False after removal), shape ``(N,)``.
        arrived: Robot reached a goal during this step, shape ``(N,)``.
        touching: Robot is in contact with another robot now, shape ``(N,)``.
        new_robot_contacts: Robot-robot contacts that began during this step.
        new_wall_contacts: Robot-wall contacts that began during this step.
    """

    time_s: float
    positions_world: np.ndarray
    velocities_world: np.ndarray
    turn_rates_radps: np.ndarray
    goals_world: np.ndarray
    at_goal: np.ndarray
    active: np.ndarray
    arrived: np.ndarray
    touching: np.ndarray
    new_robot_contacts: int
    new_wall_contacts: int


@dataclass(frozen=True)
class ContactEvent:
    """A contact that began: robot-robot (``other`` is a robot index) or robot-wall (``other=-1``).

    Attributes:
        time_s: Simulated time at which the contact began.
        robot: Index of the robot.
        other: Index of the other robot, or -1 for a wall.
        point_world: Contact point, metres.
    """

    time_s: float
    robot: int
    other: int
    point_world: tuple[float, float]
