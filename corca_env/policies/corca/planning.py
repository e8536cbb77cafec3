"""The compiled C-ORCA step for a team: the rules, ORCA with their shares, deadlock recovery.

Each row is one robot and is computed from that row's own state, goal and perceived neighbours
alone (plus its own rule state), so the team kernel is exactly ``n`` decentralized controllers.
Rule state per robot: ``lanes[i] = (start_x, start_y, goal_x, goal_y)`` of the keep-left lane
(valid where ``has_lane[i]``), ``timers[i] = (blocked_s, yield_s, squeeze_s)`` and
``yield_dirs[i]``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from corca_env.geometry import ray_segment_hit
from corca_env.policies.corca.rules import (
    SAME_DIRECTION,
    STANDING,
    RuleConstants,
    RuleFlags,
    compass_yields,
    in_velocity_obstacle,
    lane_velocity,
    overtake_targets,
    overtakers,
    relations,
    responsibilities,
    rotate,
    unit,
)
from corca_env.policies.orca.velocity import compute_new_velocity


@njit(cache=True)
def passing_side(
    position: np.ndarray,
    direction: np.ndarray,
    rel: np.ndarray,
    rel_pos: np.ndarray,
    combined: np.ndarray,
    passing: np.ndarray,
    radius: float,
    walls: np.ndarray,
) -> float:
    """Side of the lane change past the nearest overtake target: -1 right, +1 left.

    A moving target is passed on its right, as left-hand traffic overtakes; a standing one is an
    obstacle and is passed on the side the robot already is on. Either way the other side is
    taken when only it leaves the room a passing disc needs against the known walls
    (``combined + radius`` from the target's centre), so a robot parked off-centre in a corridor
    is passed where it can be passed at all.
    """
    nearest, nearest_dist = -1, np.inf
    for j in range(rel_pos.shape[0]):
        dist = math.hypot(rel_pos[j, 0], rel_pos[j, 1])
        if passing[j] and dist < nearest_dist:
            nearest, nearest_dist = j, dist
    target = position + rel_pos[nearest]
    need = combined[nearest] + radius
    left = np.array([-direction[1], direction[0]])
    lateral = rel_pos[nearest, 0] * left[0] + rel_pos[nearest, 1] * left[1]
    side = -1.0 if not rel[nearest, STANDING] or lateral > 0.0 else 1.0
    room = free_distance(target, side * left, walls, need)
    if room < need <= free_distance(target, -side * left, walls, need):
        side = -side
    return side


@njit(cache=True)
def lane_change_angle(
    direction: np.ndarray,
    rel_pos: np.ndarray,
    combined: np.ndarray,
    passing: np.ndarray,
    side: float,
    c: RuleConstants,
) -> float:
    """How far off its direction of travel an overtaker heads: at least ``overtake_angle_deg``.

    Steeper where that slight angle would not clear the nearest overtake target: the heading
    then aims at the point beside it, ``combined + overtake_clearance_m`` to the passing
    ``side`` of its centre (at most 90 degrees). A robot abreast of a parked one thus steps out
    sideways instead of steering into it.
    """
    nearest, nearest_dist = -1, np.inf
    for j in range(rel_pos.shape[0]):
        dist = math.hypot(rel_pos[j, 0], rel_pos[j, 1])
        if passing[j] and dist < nearest_dist:
            nearest, nearest_dist = j, dist
    along = rel_pos[nearest, 0] * direction[0] + rel_pos[nearest, 1] * direction[1]
    lateral = rel_pos[nearest, 1] * direction[0] - rel_pos[nearest, 0] * direction[1]
    aside = side * lateral + combined[nearest] + c.overtake_clearance_m
    needed = math.atan2(aside, max(along, 1e-9))
    return min(max(needed, c.overtake_angle_rad), 0.5 * math.pi)


@njit(cache=True)
def shape_preference(
    pref0: np.ndarray,
    position: np.ndarray,
    velocity: np.ndarray,
    lane_start: np.ndarray,
    goal: np.ndarray,
    direction: np.ndarray,
    rel: np.ndarray,
    rel_pos: np.ndarray,
    neighbor_vel: np.ndarray,
    combined: np.ndarray,
    overtaken_by: np.ndarray,
    radius: float,
    walls: np.ndarray,
    time_horizon: float,
    on: RuleFlags,
    c: RuleConstants,
) -> np.ndarray:
    """Apply keep-left, overtaking and left-turn to the goal-seeking preferred velocity.

    ``radius`` is the own ORCA radius and ``walls`` the known segments (the passing side).
    """
    k = rel_pos.shape[0]
    speed = math.hypot(pref0[0], pref0[1])
    others_near = False
    for j in range(k):
        if not rel[j, SAME_DIRECTION] and math.hypot(rel_pos[j, 0], rel_pos[j, 1]) < c.lane_range_m:
            others_near = True
    overtaken = overtaken_by.any()
    pref = pref0.copy()
    if (on.keep_left and others_near) or overtaken:
        pref = lane_velocity(position, lane_start, goal, c.lane_offset_m, c.lane_lookahead_m, speed)
    passing = np.zeros(k, dtype=np.bool_)
    if on.overtaking:
        passing = overtake_targets(rel, rel_pos, neighbor_vel, direction, speed, combined, c)
        if passing.any():
            side = passing_side(position, direction, rel, rel_pos, combined, passing, radius, walls)
            angle = lane_change_angle(direction, rel_pos, combined, passing, side, c)
            pref = rotate(direction, side * angle) * speed
        if overtaken:
            own = max(math.hypot(velocity[0], velocity[1]), c.moving_mps)
            pref = pref * min(1.0, own / max(speed, 1e-12))
    if on.left_turn and (pref[0] != 0.0 or pref[1] != 0.0):
        wish = in_velocity_obstacle(rel_pos, pref - neighbor_vel, combined, time_horizon)
        for j in range(k):
            if not rel[j, SAME_DIRECTION] and not passing[j] and wish[j]:
                return rotate(pref, c.left_turn_rad)
    return pref


@njit(cache=True)
def plan_preferences(
    positions: np.ndarray,
    velocities: np.ndarray,
    goals: np.ndarray,
    headings: np.ndarray,
    pref0s: np.ndarray,
    max_speeds: np.ndarray,
    neighbors: np.ndarray,
    counts: np.ndarray,
    radii: np.ndarray,
    walls: np.ndarray,
    dt: float,
    time_horizon: float,
    on: RuleFlags,
    c: RuleConstants,
    lanes: np.ndarray,
    has_lane: np.ndarray,
    timers: np.ndarray,
    yield_dirs: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per robot: classify the neighbours, set the shares and shape the preferred velocity.

    Args:
        positions: ``(n, 2)`` world frame.
        velocities: ``(n, 2)`` world frame.
        goals: ``(n, 2)``.
        headings: ``(n,)``, the direction of travel when there is no goal velocity.
        pref0s: ``(n, 2)`` goal-seeking preferred velocities.
        max_speeds: ``(n,)``.
        neighbors: ``(n, K, 5)`` perceived neighbours, relative positions, padded.
        counts: ``(n,)`` valid neighbour rows.
        radii: ``(n,)`` ORCA planning radii.
        walls: ``(m, 4)`` known wall segments ``(ax, ay, bx, by)`` (the passing side).
        dt: Control step, seconds (advances the yield timer).
        time_horizon: ORCA's agent time horizon (the conflict test's).
        on: Rule switches.
        c: Rule thresholds.
        lanes: Rule state, updated in place (module docstring).
        has_lane: Same.
        timers: Same.
        yield_dirs: Same.

    Returns:
        ``(prefs (n, 2), shares (n, K), directions (n, 2))``.
    """
    n, width = neighbors.shape[0], neighbors.shape[1]
    prefs = np.empty((n, 2))
    shares = np.full((n, width), 0.5)
    directions = np.empty((n, 2))
    for i in range(n):
        m = counts[i]
        rel_pos = np.ascontiguousarray(neighbors[i, :m, 0:2])
        neighbor_vel = np.ascontiguousarray(neighbors[i, :m, 2:4])
        combined = radii[i] + neighbors[i, :m, 4]
        position, velocity, goal = positions[i], velocities[i], goals[i]
        direction = unit(pref0s[i])
        if direction[0] == 0.0 and direction[1] == 0.0:
            direction = np.array([math.cos(headings[i]), math.sin(headings[i])])
        if not has_lane[i] or lanes[i, 2] != goal[0] or lanes[i, 3] != goal[1]:
            lanes[i, 0], lanes[i, 1], lanes[i, 2], lanes[i, 3] = (
                position[0], position[1], goal[0], goal[1]
            )  # fmt: skip
            has_lane[i] = True
        rel = relations(rel_pos, neighbor_vel, velocity, direction, combined, time_horizon, c)
        overtaken_by = np.zeros(m, dtype=np.bool_)
        if on.overtaking:
            overtaken_by = overtakers(
                rel,
                rel_pos,
                neighbor_vel,
                velocity,
                direction,
                math.hypot(pref0s[i, 0], pref0s[i, 1]),
                c,
            )
        shares[i, :m] = responsibilities(rel, overtaken_by, on, c)
        if timers[i, 1] > 0.0:
            timers[i, 1] -= dt
            prefs[i] = yield_dirs[i] * min(c.yield_speed_mps, max_speeds[i])
        else:
            prefs[i] = shape_preference(
                pref0s[i], position, velocity, lanes[i, 0:2], goal, direction, rel, rel_pos,
                neighbor_vel, combined, overtaken_by, radii[i], walls, time_horizon, on, c,
            )  # fmt: skip
        directions[i] = direction
    return prefs, shares, directions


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
def yield_direction(
    position: np.ndarray, blocker: np.ndarray, walls: np.ndarray, need: float
) -> np.ndarray:
    """Where a yielding robot backs off: straight away from its blocker, else sideways.

    Away from the blocker if the walls leave ``need`` metres that way; otherwise the first of
    the two perpendiculars (the away direction turned left, then right) that does; otherwise
    straight away. A robot pinned against a wall by its blocker thus steps aside instead of
    pressing into the wall (which left three robots at a wall yielding forever in one hour of
    roaming).
    """
    away = -unit(blocker)
    for angle in (0.0, 0.5 * math.pi, -0.5 * math.pi):
        candidate = rotate(away, angle)
        if free_distance(position, candidate, walls, need) >= need:
            return candidate
    return away


@njit(cache=True)
def advance_recovery(
    positions: np.ndarray,
    at_goal: np.ndarray,
    pref0s: np.ndarray,
    velocities: np.ndarray,
    new_velocities: np.ndarray,
    directions: np.ndarray,
    neighbors: np.ndarray,
    counts: np.ndarray,
    radii: np.ndarray,
    dt: float,
    walls: np.ndarray,
    c: RuleConstants,
    timers: np.ndarray,
    yield_dirs: np.ndarray,
) -> None:
    """Deadlock recovery: advance each block timer; when one expires, apply the compass rule.

    A robot is blocked when it has somewhere to go but neither moves nor is given a velocity by
    ORCA, with a robot ahead within the combined radius plus ``block_range_m``. Blocked for
    ``block_time_s``, it yields (backs off along :func:`yield_direction` from its nearest blocker
    for ``yield_time_s``) iff :func:`~.rules.compass_yields` says so. Robots already yielding
    skip. ``walls`` are the known segments, ``(m, 4)``.
    """
    slow = c.block_speed_mps
    for i in range(at_goal.shape[0]):
        if timers[i, 1] > 0.0:
            continue
        ex, ey = directions[i, 0], directions[i, 1]
        nearest, nearest_dist = -1, np.inf
        for j in range(counts[i]):
            px, py = neighbors[i, j, 0], neighbors[i, j, 1]
            dist = math.hypot(px, py)
            ahead = px * ex + py * ey > 0.0
            close = dist < radii[i] + neighbors[i, j, 4] + c.block_range_m
            if ahead and close and dist < nearest_dist:
                nearest, nearest_dist = j, dist
        blocked = (
            not at_goal[i]
            and nearest >= 0
            and math.hypot(pref0s[i, 0], pref0s[i, 1]) > slow
            and math.hypot(velocities[i, 0], velocities[i, 1]) < slow
            and math.hypot(new_velocities[i, 0], new_velocities[i, 1]) < slow
        )
        timers[i, 0] = timers[i, 0] + dt if blocked else 0.0
        if timers[i, 0] < c.block_time_s:
            continue
        timers[i, 0] = 0.0
        blocker = np.ascontiguousarray(neighbors[i, nearest, 0:2])
        if compass_yields(blocker, c.compass_deadband_m):
            timers[i, 1] = c.yield_time_s
            need = radii[i] + c.yield_speed_mps * c.yield_time_s
            yield_dirs[i] = yield_direction(positions[i], blocker, walls, need)


@njit(cache=True)
def squeezed(
    position: np.ndarray,
    velocity: np.ndarray,
    pref: np.ndarray,
    squeeze_radius: float,
    squeeze_speed: float,
    new: np.ndarray,
    neighbors: np.ndarray,
    shares: np.ndarray,
    vertices: np.ndarray,
    links: np.ndarray,
    orca: tuple[float, int, float, float],
    dt: float,
    c: RuleConstants,
) -> np.ndarray:
    """The squeeze rule: ORCA's answer at the squeeze speed and radius where the full one stops.

    A robot is stopped short when it wants to move (preference above ``block_speed_mps``) and
    ORCA's full-speed answer ``new`` is below that speed. At the lower speed limit the margins
    that grow with speed are smaller (:func:`~corca_env.policies.corca.policy.squeeze_margins`),
    which can open a gap that the full-speed disc does not fit. Returns that answer if it moves,
    else ``new`` unchanged.

    Args:
        position: ``(2,)`` own position.
        velocity: ``(2,)`` own velocity.
        pref: ``(2,)`` the shaped preferred velocity.
        squeeze_radius: Planning radius at ``squeeze_speed``.
        squeeze_speed: Speed limit while squeezing.
        new: ``(2,)`` ORCA's full-speed answer.
        neighbors: ``(k, 5)`` perceived neighbours, absolute positions, with the clearance
            kept while squeezing.
        shares: ``(k,)`` the rules' shares.
        vertices: Obstacle vertices (:class:`~corca_env.policies.orca.lines.ObstacleSet`).
        links: Obstacle links, same.
        orca: ``(neighbor_dist, max_neighbors, time_horizon, time_horizon_obst)``.
        dt: Control step, seconds.
        c: Rule thresholds.
    """
    slow = c.block_speed_mps
    if math.hypot(pref[0], pref[1]) <= slow or math.hypot(new[0], new[1]) >= slow:
        return new
    neighbor_dist, max_neighbors, time_horizon, time_horizon_obst = orca
    vx, vy = compute_new_velocity(
        position, velocity, pref, squeeze_radius, squeeze_speed, neighbors, shares, vertices,
        links, neighbor_dist, max_neighbors, time_horizon, time_horizon_obst, dt,
    )  # fmt: skip
    if math.hypot(vx, vy) < slow:
        return new
    return np.array([vx, vy])


@njit(cache=True)
def corca_velocities(
    positions: np.ndarray,
    velocities: np.ndarray,
    goals: np.ndarray,
    headings: np.ndarray,
    at_goal: np.ndarray,
    pref0s: np.ndarray,
    max_speeds: np.ndarray,
    neighbors: np.ndarray,
    counts: np.ndarray,
    radii: np.ndarray,
    squeeze_radii: np.ndarray,
    squeeze_cuts: np.ndarray,
    walls: np.ndarray,
    vertices: np.ndarray,
    links: np.ndarray,
    orca: tuple[float, int, float, float],
    dt: float,
    on: RuleFlags,
    c: RuleConstants,
    lanes: np.ndarray,
    has_lane: np.ndarray,
    timers: np.ndarray,
    yield_dirs: np.ndarray,
) -> np.ndarray:
    """One C-ORCA step for ``n`` robots: :func:`plan_preferences`, ORCA, :func:`advance_recovery`.

    Every perceived neighbour is seen ``robot_clearance_m`` larger than perceived.

    Args:
        positions: As in :func:`plan_preferences` (``neighbors`` hold relative positions).
        velocities: Same.
        goals: Same.
        headings: Same.
        at_goal: ``(n,)`` bool, for :func:`advance_recovery`.
        pref0s: As in :func:`plan_preferences`.
        max_speeds: Same.
        neighbors: Same.
        counts: Same.
        radii: Same.
        squeeze_radii: ``(n,)`` ORCA planning radii at ``squeeze_speed_mps`` (:func:`squeezed`).
        squeeze_cuts: ``(n,)`` how much of ``robot_clearance_m`` each robot sheds from its
            neighbours' radii while squeezing (the share that scales with speed).
        walls: ``(m, 4)`` known wall segments ``(ax, ay, bx, by)``, for the yield direction.
        vertices: Obstacle vertices (:class:`~corca_env.policies.orca.lines.ObstacleSet`).
        links: Obstacle links, same.
        orca: ``(neighbor_dist, max_neighbors, time_horizon, time_horizon_obst)``.
        dt: Control step, seconds.
        on: Rule switches.
        c: Rule thresholds.
        lanes: Rule state, updated in place (module docstring).
        has_lane: Same.
        timers: Same.
        yield_dirs: Same.

    Returns:
        ``(n, 2)`` new world-frame velocities.
    """
    neighbor_dist, max_neighbors, time_horizon, time_horizon_obst = orca
    neighbors = neighbors.copy()
    neighbors[:, :, 4] += c.robot_clearance_m
    prefs, shares, directions = plan_preferences(
        positions, velocities, goals, headings, pref0s, max_speeds, neighbors, counts, radii, walls,
        dt, time_horizon, on, c, lanes, has_lane, timers, yield_dirs,
    )  # fmt: skip
    new = np.empty((positions.shape[0], 2))
    for i in range(positions.shape[0]):
        m = counts[i]
        absolute = neighbors[i, :m].copy()
        absolute[:, 0] += positions[i, 0]
        absolute[:, 1] += positions[i, 1]
        squeezing = timers[i, 2] > 0.0
        radius, speed = radii[i], max_speeds[i]
        tight = absolute
        if squeeze_cuts[i] > 0.0:
            tight = absolute.copy()
            tight[:, 4] -= squeeze_cuts[i]
        if squeezing:
            timers[i, 2] -= dt
            radius, speed = squeeze_radii[i], min(speed, c.squeeze_speed_mps)
            absolute = tight
        new[i, 0], new[i, 1] = compute_new_velocity(
            positions[i], velocities[i], prefs[i], radius, speed, absolute, shares[i, :m],
            vertices, links, neighbor_dist, max_neighbors, time_horizon, time_horizon_obst, dt,
        )  # fmt: skip
        if on.squeeze and not squeezing and squeeze_radii[i] < radii[i]:
            squeeze = squeezed(
                positions[i], velocities[i], prefs[i], squeeze_radii[i],
                min(speed, c.squeeze_speed_mps), new[i], tight, shares[i, :m], vertices,
                links, orca, dt, c,
            )  # fmt: skip
            if squeeze[0] != new[i, 0] or squeeze[1] != new[i, 1]:
                new[i] = squeeze
                timers[i, 2] = c.squeeze_time_s
    if on.deadlock_recovery:
        advance_recovery(
            positions, at_goal, pref0s, velocities, new, directions, neighbors, counts, radii,
            dt, walls, c, timers, yield_dirs,
        )  # fmt: skip
    return new
