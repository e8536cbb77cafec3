"""What every C-ORCA rule shares: the neighbour relations, the rule constants, the rule state.

Everything here is computed by robot ``i`` from its :class:`~corca_env.data_types.RobotObservation`
alone. For neighbour ``j``: ``rel_pos = p_j - p_i``, ``rel_vel = v_i - v_j`` and the *direction of
travel* ``e`` is the unit preferred velocity towards the goal (the heading when there is none).
A *bearing* is the angle of ``rel_pos`` from ``e``, counter-clockwise positive (left > 0).

Definitions (thresholds in :class:`~corca_env.policies.corca.params.RuleThresholds`):

* **conflict**: ``rel_vel`` lies inside the truncated velocity obstacle of the pair, i.e. at the
  present velocities the two ORCA discs touch within the time horizon (or already overlap). The
  test is point-symmetric, so both robots of a pair reach the same answer from their own views.
* **standing**: speed below ``moving_mps``. **same direction**: moving, velocity within
  ``same_direction_deg`` of ``e``. **head-on**: moving, velocity within ``head_on_deg`` of ``-e``.
* **ahead**: in front of the line through oneself across the direction of travel;
  **behind**: bearing within ``behind_deg`` of 180 deg.
* **on the right**: bearing in ``[-right_max_deg, -right_min_deg]`` and neither same direction nor
  head-on (a crossing robot, the case the right-priority rule is about).
* **overtake target**: ahead, same direction or standing, ``slower_mps`` below the own preferred
  speed along ``e``, closer than ``overtake_range_m`` and laterally within the combined radius
  plus ``overtake_clearance_m``. **overtaker**: behind, same direction, ``slower_mps`` faster
  along ``e`` than oneself, taken as the faster of the own speed along ``e`` and the own
  preferred speed (a robot held up by a third one is not overtaken by its peers queueing behind
  it), closer than ``overtake_range_m``.

The functions take the thresholds as :class:`RuleConstants` (angles as radians and cosines),
made once by :func:`constants`, so that the per-step team kernel and the tests call the very same
compiled code. Named tuples of arrays carry what the kernels pass around: :class:`RuleState` (one
row per robot, kept between steps), :class:`Neighborhood` (one robot's view of its neighbours
this step), :class:`World` (the known walls) and :class:`OrcaSettings`; numba compiles them as
tuples, so naming the fields costs nothing at run time.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from corca_env.geometry import ray_segment_hit
from corca_env.policies.corca.params import RuleSwitches, RuleThresholds
from corca_env.policies.orca.velocity import compute_new_velocity

RECIPROCAL_SHARE = 0.5
"""ORCA's reciprocal share of the avoidance (RVO2), the floor of every C-ORCA share."""

CONFLICT, STANDING, SAME_DIRECTION, HEAD_ON, BEHIND, ON_RIGHT = range(6)
"""Columns of the ``(k, 6)`` boolean table :func:`relations` returns, one row per neighbour."""


class RuleConstants(NamedTuple):
    """:class:`RuleThresholds` in the form the compiled rules use (see :func:`constants`)."""

    yield_share: float
    cos_same_direction: float
    cos_head_on: float
    right_min_rad: float
    right_max_rad: float
    moving_mps: float
    slower_mps: float
    behind_min_rad: float
    overtake_range_m: float
    overtake_clearance_m: float
    overtake_angle_rad: float
    lane_offset_m: float
    lane_lookahead_m: float
    lane_range_m: float
    passage_range_m: float
    lane_width_max_m: float
    lane_ahead_m: float
    left_turn_rad: float
    block_speed_mps: float
    block_range_m: float
    block_time_s: float
    yield_time_s: float
    yield_speed_mps: float
    compass_deadband_m: float
    stuck_time_s: float
    stuck_progress_m: float
    squeeze_speed_mps: float
    squeeze_time_s: float
    robot_clearance_m: float
    echo_margin_m: float
    echo_range_m: float
    echo_wall_tol_m: float
    echo_disc_tol_m: float


class RuleState(NamedTuple):
    """The rule state of ``n`` robots, one row each, kept between steps and updated in place.

    Attributes:
        lane_starts: ``(n, 2)`` where the keep-left lane of the current goal begins.
        lane_goals: ``(n, 2)`` the goal that lane leads to (a new goal starts a new lane).
        has_lane: ``(n,)`` bool, whether the lane fields are set.
        blocked_s: ``(n,)`` how long the robot has been blocked (deadlock recovery).
        yield_s: ``(n,)`` how long the robot still backs away (deadlock recovery).
        squeeze_s: ``(n,)`` how long the squeeze still lasts.
        yield_dirs: ``(n, 2)`` unit direction of the back-away manoeuvre.
        stuck_s: ``(n,)`` how long the robot has come no closer to its goal (deadlock recovery).
        stuck_goals: ``(n, 2)`` the goal that clock measures progress to.
        best_goal_m: ``(n,)`` the nearest the robot has come to that goal since the clock began.
    """

    lane_starts: np.ndarray
    lane_goals: np.ndarray
    has_lane: np.ndarray
    blocked_s: np.ndarray
    yield_s: np.ndarray
    squeeze_s: np.ndarray
    yield_dirs: np.ndarray
    stuck_s: np.ndarray
    stuck_goals: np.ndarray
    best_goal_m: np.ndarray


def fresh_state(count: int) -> RuleState:
    """Rule state for ``count`` robots before their first step."""
    return RuleState(
        lane_starts=np.zeros((count, 2)),
        lane_goals=np.zeros((count, 2)),
        has_lane=np.zeros(count, dtype=bool),
        blocked_s=np.zeros(count),
        yield_s=np.zeros(count),
        squeeze_s=np.zeros(count),
        yield_dirs=np.zeros((count, 2)),
        stuck_s=np.zeros(count),
        stuck_goals=np.full((count, 2), np.nan),
        best_goal_m=np.full(count, np.inf),
    )


class Neighborhood(NamedTuple):
    """One robot's view of its ``k`` perceived neighbours this step (module definitions).

    Attributes:
        position: ``(2,)`` own position, world frame.
        velocity: ``(2,)`` own velocity.
        direction: ``(2,)`` unit direction of travel.
        radius: Own ORCA radius.
        body_radius: Own bounding-disc radius plus the robot clearance: how an oncoming
            robot like oneself sees this one.
        squeeze_radius: Own ORCA radius while squeezing (:mod:`.squeeze`; ``radius`` with the
            squeeze off).
        squeeze_cut: How much of the robot clearance the own view of each neighbour sheds
            while squeezing (0 with the squeeze off).
        rel_pos: ``(k, 2)`` ``p_j - p_i``.
        neighbor_vel: ``(k, 2)`` neighbour velocities.
        combined: ``(k,)`` own ORCA radius plus each neighbour's (clearance included).
        rel: ``(k, 6)`` the :func:`relations` table.
    """

    position: np.ndarray
    velocity: np.ndarray
    direction: np.ndarray
    radius: float
    body_radius: float
    squeeze_radius: float
    squeeze_cut: float
    rel_pos: np.ndarray
    neighbor_vel: np.ndarray
    combined: np.ndarray
    rel: np.ndarray


class World(NamedTuple):
    """The known walls, as segments (for the rules), as ORCA's obstacle set and their gaps.

    Attributes:
        segments: ``(m, 4)`` wall segments ``(ax, ay, bx, by)``.
        vertices: Obstacle vertices (:class:`~corca_env.policies.orca.lines.ObstacleSet`).
        links: Obstacle links, same.
        passages: ``(p, 3)`` the open gaps between wall ends and walls, ``(x, y, width)``
            (:func:`~corca_env.policies.corca.rules.passage.passages`).
    """

    segments: np.ndarray
    vertices: np.ndarray
    links: np.ndarray
    passages: np.ndarray


class OrcaSettings(NamedTuple):
    """The ORCA core's numbers the kernels need (:class:`~corca_env.policies.orca.OrcaParams`)."""

    neighbor_dist: float
    max_neighbors: int
    time_horizon: float
    time_horizon_obst: float


class OrcaProblem(NamedTuple):
    """One robot's ORCA call: its state, its preferred velocity and the neighbours it avoids.

    Attributes:
        position: ``(2,)`` own position.
        velocity: ``(2,)`` own velocity.
        pref: ``(2,)`` preferred velocity.
        radius: ORCA planning radius.
        speed: Speed limit.
        neighbors: ``(k, 5)`` neighbours, absolute positions.
        shares: ``(k,)`` the own share of the avoidance per neighbour.
    """

    position: np.ndarray
    velocity: np.ndarray
    pref: np.ndarray
    radius: float
    speed: float
    neighbors: np.ndarray
    shares: np.ndarray


class RuleFlags(NamedTuple):
    """:class:`RuleSwitches` as a tuple the compiled kernels accept."""

    right_priority: bool
    keep_left: bool
    overtaking: bool
    left_turn: bool
    deadlock_recovery: bool
    squeeze: bool
    turn_guard: bool
    brake_guard: bool
    passage_priority: bool
    echo_brake_guard: bool


def constants(th: RuleThresholds) -> RuleConstants:
    """The compiled rules' form of ``th``: degrees become radians or cosines."""
    return RuleConstants(
        yield_share=th.yield_share,
        cos_same_direction=math.cos(math.radians(th.same_direction_deg)),
        cos_head_on=math.cos(math.radians(th.head_on_deg)),
        right_min_rad=math.radians(th.right_min_deg),
        right_max_rad=math.radians(th.right_max_deg),
        moving_mps=th.moving_mps,
        slower_mps=th.slower_mps,
        behind_min_rad=math.pi - math.radians(th.behind_deg),
        overtake_range_m=th.overtake_range_m,
        overtake_clearance_m=th.overtake_clearance_m,
        overtake_angle_rad=math.radians(th.overtake_angle_deg),
        lane_offset_m=th.lane_offset_m,
        lane_lookahead_m=th.lane_lookahead_m,
        lane_range_m=th.lane_range_m,
        passage_range_m=th.passage_range_m,
        lane_width_max_m=th.lane_width_max_m,
        lane_ahead_m=th.lane_ahead_m,
        left_turn_rad=math.radians(th.left_turn_deg),
        block_speed_mps=th.block_speed_mps,
        block_range_m=th.block_range_m,
        block_time_s=th.block_time_s,
        yield_time_s=th.yield_time_s,
        yield_speed_mps=th.yield_speed_mps,
        compass_deadband_m=th.compass_deadband_m,
        stuck_time_s=th.stuck_time_s,
        stuck_progress_m=th.stuck_progress_m,
        squeeze_speed_mps=th.squeeze_speed_mps,
        squeeze_time_s=th.squeeze_time_s,
        robot_clearance_m=th.robot_clearance_m,
        echo_margin_m=th.echo_margin_m,
        echo_range_m=th.echo_range_m,
        echo_wall_tol_m=th.echo_wall_tol_m,
        echo_disc_tol_m=th.echo_disc_tol_m,
    )


def flags(switches: RuleSwitches) -> RuleFlags:
    """The compiled kernels' form of ``switches``."""
    return RuleFlags(
        right_priority=switches.right_priority,
        keep_left=switches.keep_left,
        overtaking=switches.overtaking,
        left_turn=switches.left_turn,
        deadlock_recovery=switches.deadlock_recovery,
        squeeze=switches.squeeze,
        turn_guard=switches.turn_guard,
        brake_guard=switches.brake_guard,
        passage_priority=switches.passage_priority,
        echo_brake_guard=switches.echo_brake_guard,
    )


@njit(cache=True)
def unit(vector: np.ndarray) -> np.ndarray:
    """``vector`` scaled to length 1 (a zero vector stays zero)."""
    norm = math.hypot(vector[0], vector[1])
    if norm == 0.0:
        return np.zeros(2)
    return np.array([vector[0] / norm, vector[1] / norm])


@njit(cache=True)
def rotate(vector: np.ndarray, angle_rad: float) -> np.ndarray:
    """``vector`` rotated counter-clockwise by ``angle_rad`` (negative turns right)."""
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([c * vector[0] - s * vector[1], s * vector[0] + c * vector[1]])


@njit(cache=True)
def in_velocity_obstacle(
    rel_pos: np.ndarray, rel_vel: np.ndarray, combined_radius: np.ndarray, time_horizon: float
) -> np.ndarray:
    """Whether each pair is in conflict: the discs touch within ``time_horizon`` at ``rel_vel``.

    The truncated velocity obstacle of ORCA: ``rel_vel`` is inside iff the closest approach of
    ``rel_pos - rel_vel * t`` over ``t`` in ``[0, time_horizon]`` is below the combined radius.
    Replacing ``(rel_pos, rel_vel)`` by ``(-rel_pos, -rel_vel)`` gives the same answer.

    Args:
        rel_pos: Shape ``(k, 2)``, ``p_j - p_i``.
        rel_vel: Shape ``(k, 2)``, ``v_i - v_j``.
        combined_radius: Shape ``(k,)``, sum of the two ORCA radii.
        time_horizon: Horizon of the velocity obstacle, seconds.
    """
    out = np.empty(rel_pos.shape[0], dtype=np.bool_)
    for k in range(rel_pos.shape[0]):
        px, py, vx, vy = rel_pos[k, 0], rel_pos[k, 1], rel_vel[k, 0], rel_vel[k, 1]
        speed_sq = vx * vx + vy * vy
        t = min(max((px * vx + py * vy) / speed_sq, 0.0), time_horizon) if speed_sq > 0 else 0.0
        gx, gy = px - vx * t, py - vy * t
        out[k] = gx * gx + gy * gy < combined_radius[k] * combined_radius[k]
    return out


@njit(cache=True)
def relations(
    rel_pos: np.ndarray,
    neighbor_vel: np.ndarray,
    own_vel: np.ndarray,
    direction: np.ndarray,
    combined_radius: np.ndarray,
    time_horizon: float,
    c: RuleConstants,
) -> np.ndarray:
    """Classify every neighbour from this robot's view (definitions in the module docstring).

    Returns:
        ``(k, 6)`` booleans, columns :data:`CONFLICT` ... :data:`ON_RIGHT`.
    """
    k = rel_pos.shape[0]
    table = np.zeros((k, 6), dtype=np.bool_)
    rel_vel = np.empty((k, 2))
    ex, ey = direction[0], direction[1]
    for j in range(k):
        vx, vy = neighbor_vel[j, 0], neighbor_vel[j, 1]
        rel_vel[j, 0], rel_vel[j, 1] = own_vel[0] - vx, own_vel[1] - vy
        speed = math.hypot(vx, vy)
        standing = speed < c.moving_mps
        cos_dir = 0.0 if standing else (vx * ex + vy * ey) / speed
        same = not standing and cos_dir >= c.cos_same_direction
        head_on = not standing and cos_dir <= -c.cos_head_on
        px, py = rel_pos[j, 0], rel_pos[j, 1]
        bearing = math.atan2(-px * ey + py * ex, px * ex + py * ey)
        right = -c.right_max_rad <= bearing <= -c.right_min_rad
        table[j, STANDING] = standing
        table[j, SAME_DIRECTION] = same
        table[j, HEAD_ON] = head_on
        table[j, BEHIND] = abs(bearing) >= c.behind_min_rad
        table[j, ON_RIGHT] = right and not same and not head_on
    table[:, CONFLICT] = in_velocity_obstacle(rel_pos, rel_vel, combined_radius, time_horizon)
    return table


@njit(cache=True)
def nearest(rel_pos: np.ndarray, mask: np.ndarray) -> int:
    """Index of the nearest neighbour among those where ``mask`` holds (-1 if none)."""
    best, best_dist = -1, np.inf
    for j in range(rel_pos.shape[0]):
        dist = math.hypot(rel_pos[j, 0], rel_pos[j, 1])
        if mask[j] and dist < best_dist:
            best, best_dist = j, dist
    return best


@njit(cache=True)
def free_distance(
    position: np.ndarray, direction: np.ndarray, walls: np.ndarray, reach: float
) -> float:
    """Distance from ``position`` along the unit ``direction`` to the nearest wall (``reach`` max).

    Args:
        position: ``(2,)``.
        direction: ``(2,)`` unit vector.
        walls: ``(m, 4)`` segments ``(ax, ay, bx, by)``.
        reach: Largest distance of interest.
    """
    best = reach
    for w in range(walls.shape[0]):
        best = ray_segment_hit(position[0], position[1], direction[0], direction[1], walls[w], best)
    return best


@njit(cache=True)
def solve(problem: OrcaProblem, world: World, orca: OrcaSettings, dt: float) -> np.ndarray:
    """ORCA's new velocity ``(2,)`` for ``problem`` (``orca.velocity.compute_new_velocity``)."""
    p = problem
    vx, vy = compute_new_velocity(
        p.position, p.velocity, p.pref, p.radius, p.speed, p.neighbors, p.shares, world.vertices,
        world.links, orca.neighbor_dist, orca.max_neighbors, orca.time_horizon,
        orca.time_horizon_obst, dt,
    )  # fmt: skip
    return np.array([vx, vy])
