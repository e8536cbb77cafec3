"""C-ORCA as a decentralized policy: ORCA plus switchable traffic rules, one instance per robot."""

from __future__ import annotations

import math

import numpy as np

from corca_env.data_types import RobotObservation
from corca_env.policies.corca import rules
from corca_env.policies.corca.params import CorcaParams
from corca_env.policies.drive import velocity_to_action
from corca_env.policies.goal_seek import preferred_velocity
from corca_env.policies.orca.lines import WallCache
from corca_env.policies.orca.policy import planning_radius
from corca_env.policies.orca.velocity import compute_velocity


class CorcaPolicy:
    """ORCA towards the goal with traffic-rule priorities (:mod:`.rules`), tracked on the drive.

    Each step, from the robot's own observation only: classify the neighbours, set the per-pair
    shares (right priority, overtaking), shape the preferred velocity (keep-left lane, overtaking
    lane change, left turn) and solve ORCA with those shares. Deadlock recovery: blocked for
    ``block_time_s``, the robot applies the compass convention to its nearest blocker and, if it
    is the one to yield, backs away to its left for ``yield_time_s``. The rule state (lane, block
    and yield timers) lives in the instance and is cleared by :meth:`reset`.

    Args:
        params: C-ORCA settings; defaults to :class:`CorcaParams`'s.
    """

    def __init__(self, params: CorcaParams | None = None) -> None:
        self.params = params if params is not None else CorcaParams()
        self._walls = WallCache()
        self.reset()

    def reset(self, seed: int | None = None) -> None:
        """Clear the lane, the timers and the wall cache (the policy draws no random numbers)."""
        self._lane_start: np.ndarray | None = None
        self._lane_goal: np.ndarray | None = None
        self._blocked_s = 0.0
        self._yield_s = 0.0
        self._yield_dir = np.zeros(2)
        self._walls.clear()

    @property
    def yielding(self) -> bool:
        """Whether the robot is backing away under deadlock recovery."""
        return self._yield_s > 0.0

    def act(self, observation: RobotObservation) -> np.ndarray:
        """Normalized action, shape ``(2,)``, in ``[-1, 1]``."""
        return velocity_to_action(self.desired_velocity(observation), observation)

    def desired_velocity(self, observation: RobotObservation) -> np.ndarray:
        """C-ORCA's new world-frame velocity for this robot (before drive tracking)."""
        p = self.params
        on, th = p.rules, p.thresholds
        radius, max_speed = self._radius_and_speed(observation)
        position = np.asarray(observation.position_world, dtype=np.float64)
        velocity = np.asarray(observation.velocity_world, dtype=np.float64)
        goal = np.asarray(observation.goal_world, dtype=np.float64)
        pref0 = preferred_velocity(position, goal, max_speed, p.orca.slowdown_dist_m)
        heading = observation.heading_rad
        direction = rules.unit(pref0)
        if not direction.any():
            direction = np.array([math.cos(heading), math.sin(heading)])
        self._update_lane(position, goal)
        rows = np.array(observation.neighbors, dtype=np.float64).reshape(-1, 5)
        rel_pos, neighbor_vel = rows[:, :2], rows[:, 2:4]
        combined = radius + rows[:, 4]
        rel = rules.relations(
            rel_pos, neighbor_vel, velocity, direction, combined, p.orca.time_horizon, th
        )
        overtaken_by = np.zeros(len(rows), dtype=bool)
        if on.overtaking:
            overtaken_by = rules.overtakers(rel, rel_pos, neighbor_vel, velocity, direction, th)
        shares = rules.responsibilities(rel, overtaken_by, on, th)
        absolute = rows.copy()
        absolute[:, :2] += position
        if self._yield_s > 0.0:
            self._yield_s -= observation.dt_s
            pref = self._yield_dir * min(th.yield_speed_mps, max_speed)
        else:
            pref = self._shape_preference(
                pref0, position, goal, direction, rel, rows, overtaken_by, radius, observation
            )
        obstacles = self._walls.get(observation.walls)
        new = compute_velocity(
            position,
            velocity,
            pref,
            radius,
            max_speed,
            absolute,
            obstacles,
            p.orca,
            observation.dt_s,
            responsibility=shares,
        )
        if on.deadlock_recovery and self._yield_s <= 0.0:
            self._recover(observation, pref0, velocity, new, direction, rel_pos, combined)
        return new

    def _shape_preference(
        self,
        pref0: np.ndarray,
        position: np.ndarray,
        goal: np.ndarray,
        direction: np.ndarray,
        rel: rules.PairRelations,
        rows: np.ndarray,
        overtaken_by: np.ndarray,
        radius: float,
        observation: RobotObservation,
    ) -> np.ndarray:
        """Apply keep-left, overtaking and left-turn to the goal-seeking preferred velocity."""
        on, th = self.params.rules, self.params.thresholds
        speed = math.hypot(float(pref0[0]), float(pref0[1]))
        rel_pos, neighbor_vel = rows[:, :2], rows[:, 2:4]
        dist = np.hypot(rel_pos[:, 0], rel_pos[:, 1])
        pref = pref0
        passing = np.zeros(len(rows), dtype=bool)
        velocity = np.asarray(observation.velocity_world, dtype=np.float64)
        overtaken = bool(overtaken_by.any())
        others_near = bool(np.any(~rel.same_direction & (dist < th.lane_range_m)))
        lane = (on.keep_left and others_near) or overtaken
        if lane and self._lane_start is not None:
            pref = rules.lane_velocity(
                position, self._lane_start, goal, th.lane_offset_m, th.lane_lookahead_m, speed
            )
        combined = radius + rows[:, 4]
        if on.overtaking:
            targets = rules.overtake_targets(
                rel, rel_pos, neighbor_vel, direction, speed, combined, th
            )
            if targets.any():
                pref = rules.rotate(pref, -math.radians(th.overtake_angle_deg))
            passing = targets
            if overtaken:
                own = max(math.hypot(float(velocity[0]), float(velocity[1])), th.moving_mps)
                pref = pref * min(1.0, own / max(speed, 1e-12))
        if on.left_turn and pref.any():
            others = ~rel.same_direction & ~passing
            wish = rules.in_velocity_obstacle(
                rel_pos, pref[None, :] - neighbor_vel, combined, self.params.orca.time_horizon
            )
            if np.any(others & wish):
                pref = rules.rotate(pref, math.radians(th.left_turn_deg))
        return pref

    def _recover(
        self,
        observation: RobotObservation,
        pref0: np.ndarray,
        velocity: np.ndarray,
        new: np.ndarray,
        direction: np.ndarray,
        rel_pos: np.ndarray,
        combined: np.ndarray,
    ) -> None:
        """Advance the block timer; when it expires, yield if the compass convention says so."""
        th = self.params.thresholds
        slow = th.block_speed_mps
        dist = np.hypot(rel_pos[:, 0], rel_pos[:, 1])
        front = (rel_pos @ direction > 0.0) & (dist < combined + th.block_range_m)
        blocked = (
            not observation.at_goal
            and bool(front.any())
            and math.hypot(*pref0) > slow
            and math.hypot(*velocity) < slow
            and math.hypot(*new) < slow
        )
        self._blocked_s = self._blocked_s + observation.dt_s if blocked else 0.0
        if self._blocked_s < th.block_time_s:
            return
        self._blocked_s = 0.0
        blocker = rel_pos[np.flatnonzero(front)[np.argmin(dist[front])]]
        if rules.compass_yields(blocker, th.compass_deadband_m):
            self._yield_s = th.yield_time_s
            self._yield_dir = rules.back_away_direction(blocker)

    def _update_lane(self, position: np.ndarray, goal: np.ndarray) -> None:
        """Start a new lane (from here to the goal) whenever the goal changes."""
        if self._lane_goal is None or not np.array_equal(goal, self._lane_goal):
            self._lane_start = position.copy()
            self._lane_goal = goal.copy()

    def _radius_and_speed(self, observation: RobotObservation) -> tuple[float, float]:
        """The ORCA disc radius and speed limit, resolved as :class:`OrcaPolicy` does."""
        o = self.params.orca
        max_speed = o.max_speed if o.max_speed is not None else observation.max_speed_mps
        radius = planning_radius(
            o, np.array([observation.radius_m]), np.array([max_speed]), observation.drive,
            observation.dt_s,
        )  # fmt: skip
        return float(radius[0]), max_speed
