"""The compiled C-ORCA team step: goal seeking, the rules of :mod:`.rules` around ORCA, tracking.

Each row is one robot and is computed from that row's own state, goal and perceived neighbours
alone (plus its own :class:`~.rules.base.RuleState`), so the team kernel is exactly ``n``
decentralized controllers. Per robot and step: the goal-seeking preferred velocity (routed round
the known wall ends), classify the neighbours, set the shares (right priority, overtaking,
passage priority), shape the preferred velocity (keep-left lane, overtaking lane change, left
turn) unless it is backing away (deadlock recovery) or waits for a robot coming out of a
passage, solve ORCA with those shares (squeeze), advance deadlock recovery, track the new
velocity on the drive and, on ``diff``, guard the action in close quarters — one compiled call
per team (:func:`team_step`), so the policy costs little more than its arithmetic.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from corca_env.policies.corca.rules import (
    keep_left,
    left_turn,
    overtaking,
    passage,
    recovery,
    squeeze,
)
from corca_env.policies.corca.rules import right_priority as right
from corca_env.policies.corca.rules.base import (
    RECIPROCAL_SHARE,
    Neighborhood,
    OrcaProblem,
    OrcaSettings,
    RuleConstants,
    RuleFlags,
    RuleState,
    World,
    relations,
    unit,
)
from corca_env.policies.corca.rules.close_quarters import (
    Motion,
    echo_obstacles,
    guard_close_quarters,
)
from corca_env.policies.drive import HEADING_STEPS, TURN_IN_PLACE_RAD, track_rows
from corca_env.policies.goal_seek import seek_or_route_row


class Team(NamedTuple):
    """The per-robot inputs of one team step, row ``i`` for robot ``i``.

    Attributes:
        positions: ``(n, 2)`` world frame.
        velocities: ``(n, 2)`` world frame.
        goals: ``(n, 2)``.
        headings: ``(n,)``, the direction of travel when there is no goal velocity.
        at_goal: ``(n,)`` bool.
        pref0s: ``(n, 2)`` goal-seeking preferred velocities.
        max_speeds: ``(n,)``.
        radii: ``(n,)`` ORCA planning radii.
        robot_radii: ``(n,)`` bounding-disc radii.
        squeeze_radii: ``(n,)`` ORCA planning radii at ``squeeze_speed_mps``.
        squeeze_cuts: ``(n,)`` how much of ``robot_clearance_m`` each robot sheds from its
            neighbours' radii while squeezing (the share that scales with speed).
    """

    positions: np.ndarray
    velocities: np.ndarray
    goals: np.ndarray
    headings: np.ndarray
    at_goal: np.ndarray
    pref0s: np.ndarray
    max_speeds: np.ndarray
    radii: np.ndarray
    robot_radii: np.ndarray
    squeeze_radii: np.ndarray
    squeeze_cuts: np.ndarray


@njit(cache=True)
def responsibilities(
    rel: np.ndarray, overtaken_by: np.ndarray, on: RuleFlags, c: RuleConstants
) -> np.ndarray:
    """Share of the avoidance this robot takes for each neighbour (ORCA line at ``v + share u``).

    ORCA's 0.5, raised to ``yield_share`` by the switched-on give-way rules
    (:func:`.right_priority.give_way`, :func:`.overtaking.give_way`).
    """
    out = np.full(rel.shape[0], RECIPROCAL_SHARE)
    if on.right_priority:
        right.give_way(out, rel, c)
    if on.overtaking:
        overtaking.give_way(out, rel, overtaken_by, c)
    return out


@njit(cache=True)
def shape_preference(
    pref0: np.ndarray,
    goal: np.ndarray,
    lane_start: np.ndarray,
    nb: Neighborhood,
    overtaken_by: np.ndarray,
    walls: np.ndarray,
    time_horizon: float,
    on: RuleFlags,
    c: RuleConstants,
) -> np.ndarray:
    """Apply keep-left, overtaking and left-turn to the goal-seeking preferred velocity.

    ``walls`` are the known ``(m, 4)`` segments (the passing side).
    """
    speed = math.hypot(pref0[0], pref0[1])
    overtaken = bool(overtaken_by.any())
    sides = keep_left.free_across(nb, walls, c) if on.keep_left else (np.inf, np.inf)
    corridor = on.keep_left and keep_left.in_corridor(nb, sides, walls, c)
    pref = pref0.copy()
    if overtaken:
        pref = keep_left.lane_velocity(
            nb.position, lane_start, goal, c.lane_offset_m, c.lane_lookahead_m, speed
        )
    elif on.keep_left:
        pref = keep_left.keep_left(nb, pref, goal, sides, corridor, c)
    passing = np.zeros(nb.rel_pos.shape[0], dtype=np.bool_)
    if on.overtaking:
        lanes = corridor and keep_left.lanes_fit(nb, sides, c)
        pref, passing = overtaking.change_lane(
            nb, pref, speed, overtaken, walls, corridor, lanes, c
        )
    if on.left_turn:
        pref = left_turn.turn_left(nb, pref, passing, time_horizon, c)
    return pref


@njit(cache=True)
def plan_preferences(
    team: Team,
    neighbors: np.ndarray,
    counts: np.ndarray,
    world: World,
    dt: float,
    time_horizon: float,
    on: RuleFlags,
    c: RuleConstants,
    state: RuleState,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per robot: classify the neighbours, set the shares and shape the preferred velocity.

    Args:
        team: The robots' inputs.
        neighbors: ``(n, K, 5)`` perceived neighbours, relative positions, padded.
        counts: ``(n,)`` valid neighbour rows.
        world: The known walls (segments and their passages).
        dt: Control step, seconds (advances the yield clock).
        time_horizon: ORCA's agent time horizon (the conflict test's).
        on: Rule switches.
        c: Rule thresholds.
        state: Rule state, updated in place.

    Returns:
        ``(prefs (n, 2), shares (n, K), directions (n, 2))``.
    """
    n, width = neighbors.shape[0], neighbors.shape[1]
    walls = world.segments
    prefs = np.empty((n, 2))
    shares = np.full((n, width), 0.5)
    directions = np.empty((n, 2))
    for i in range(n):
        m = counts[i]
        rel_pos = np.ascontiguousarray(neighbors[i, :m, 0:2])
        neighbor_vel = np.ascontiguousarray(neighbors[i, :m, 2:4])
        combined = team.radii[i] + neighbors[i, :m, 4]
        position, velocity, goal = team.positions[i], team.velocities[i], team.goals[i]
        direction = unit(team.pref0s[i])
        if direction[0] == 0.0 and direction[1] == 0.0:
            direction = np.array([math.cos(team.headings[i]), math.sin(team.headings[i])])
        keep_left.renew_lane(state, i, position, goal)
        rel = relations(rel_pos, neighbor_vel, velocity, direction, combined, time_horizon, c)
        body = team.robot_radii[i] + c.robot_clearance_m
        squeeze_radius = team.squeeze_radii[i] if on.squeeze else team.radii[i]
        squeeze_cut = team.squeeze_cuts[i] if on.squeeze else 0.0
        nb = Neighborhood(
            position, velocity, direction, team.radii[i], body, squeeze_radius, squeeze_cut,
            rel_pos, neighbor_vel, combined, rel,
        )  # fmt: skip
        overtaken_by = np.zeros(m, dtype=np.bool_)
        if on.overtaking:
            pref_speed = math.hypot(team.pref0s[i, 0], team.pref0s[i, 1])
            overtaken_by = overtaking.overtakers(nb, pref_speed, c)
        shares[i, :m] = responsibilities(rel, overtaken_by, on, c)
        coming_out = np.zeros(m, dtype=np.bool_)
        if on.passage_priority:
            coming_out = passage.coming_out(nb, world.passages, c)
            passage.give_way(shares[i, :m], coming_out)
        if state.yield_s[i] > 0.0:
            prefs[i] = recovery.back_away(state, i, team.max_speeds[i], dt, c)
        elif on.passage_priority and passage.waits(nb, coming_out):
            prefs[i] = np.zeros(2)
        else:
            prefs[i] = shape_preference(
                team.pref0s[i], goal, state.lane_starts[i], nb, overtaken_by, walls,
                time_horizon, on, c,
            )  # fmt: skip
        directions[i] = direction
    return prefs, shares, directions


@njit(cache=True)
def corca_velocities(
    team: Team,
    neighbors: np.ndarray,
    counts: np.ndarray,
    world: World,
    orca: OrcaSettings,
    dt: float,
    on: RuleFlags,
    c: RuleConstants,
    state: RuleState,
) -> np.ndarray:
    """One C-ORCA step for ``n`` robots: :func:`plan_preferences`, ORCA, deadlock recovery.

    Every perceived neighbour is seen ``robot_clearance_m`` larger than perceived.

    Args:
        team: The robots' inputs.
        neighbors: ``(n, K, 5)`` perceived neighbours, relative positions, padded.
        counts: ``(n,)`` valid neighbour rows.
        world: The known walls.
        orca: ORCA's numbers.
        dt: Control step, seconds.
        on: Rule switches.
        c: Rule thresholds.
        state: Rule state, updated in place.

    Returns:
        ``(n, 2)`` new world-frame velocities.
    """
    neighbors = neighbors.copy()
    neighbors[:, :, 4] += c.robot_clearance_m
    prefs, shares, directions = plan_preferences(
        team, neighbors, counts, world, dt, orca.time_horizon, on, c, state
    )
    new = np.empty((team.positions.shape[0], 2))
    for i in range(team.positions.shape[0]):
        m = counts[i]
        absolute = neighbors[i, :m].copy()
        absolute[:, 0] += team.positions[i, 0]
        absolute[:, 1] += team.positions[i, 1]
        tight = absolute
        if team.squeeze_cuts[i] > 0.0:
            tight = absolute.copy()
            tight[:, 4] -= team.squeeze_cuts[i]
        position, velocity, speed = team.positions[i], team.velocities[i], team.max_speeds[i]
        full = OrcaProblem(
            position, velocity, prefs[i], team.radii[i], speed, absolute, shares[i, :m]
        )
        slow = OrcaProblem(
            position, velocity, prefs[i], team.squeeze_radii[i], min(speed, c.squeeze_speed_mps),
            tight, shares[i, :m],
        )  # fmt: skip
        new[i] = squeeze.plan(full, slow, i, world, orca, dt, on, c, state)
    if on.deadlock_recovery:
        progress = recovery.Progress(
            team.positions, team.goals, team.at_goal, team.pref0s, prefs, team.velocities, new,
            directions, team.radii,
        )  # fmt: skip
        recovery.advance_recovery(
            progress, neighbors, counts, world.segments, world.passages, dt, c, state
        )
    return new


class TeamRows(NamedTuple):
    """What :func:`team_step` reads of ``n`` robots, one row each (float64 unless noted).

    The robots' own observations (:class:`~corca_env.data_types.ObservationBatch`) and the
    margins the controller derives from their fixed facts.

    Attributes:
        positions: ``(n, 2)`` world frame.
        velocities: ``(n, 2)`` world frame.
        headings: ``(n,)`` radians.
        turn_rates: ``(n,)`` own turn rates now.
        goals: ``(n, 2)``.
        at_goal: ``(n,)`` bool.
        robot_radii: ``(n,)`` bounding-disc radii (the wall clearance of a route).
        plan_speeds: ``(n,)`` the speed limits C-ORCA plans with.
        max_speeds: ``(n,)`` the drive's speed limits (they normalize ``v``).
        max_turn_rates: ``(n,)`` the drive's turn-rate limits (they normalize ``w``).
        max_accels: ``(n,)`` linear-acceleration bounds.
        max_turn_accels: ``(n,)`` turn-acceleration bounds.
        footprints: ``(n, 4)`` own footprint boxes.
        radii: ``(n,)`` ORCA planning radii.
        squeeze_radii: ``(n,)`` as :attr:`Team.squeeze_radii`.
        squeeze_cuts: ``(n,)`` as :attr:`Team.squeeze_cuts`.
        neighbors: ``(n, K, 5)`` perceived neighbours, relative positions, padded.
        counts: ``(n,)`` int64, valid neighbour rows.
        walls_near: ``(n, W)`` bool, the known walls each robot routes round.
        sonar_ranges: ``(n, B)`` own sonar ranges (the echo brake guard's).
        sonar_mounts: ``(B, 3)`` the transducers' body-frame poses.
    """

    positions: np.ndarray
    velocities: np.ndarray
    headings: np.ndarray
    turn_rates: np.ndarray
    goals: np.ndarray
    at_goal: np.ndarray
    robot_radii: np.ndarray
    plan_speeds: np.ndarray
    max_speeds: np.ndarray
    max_turn_rates: np.ndarray
    max_accels: np.ndarray
    max_turn_accels: np.ndarray
    footprints: np.ndarray
    radii: np.ndarray
    squeeze_radii: np.ndarray
    squeeze_cuts: np.ndarray
    neighbors: np.ndarray
    counts: np.ndarray
    walls_near: np.ndarray
    sonar_ranges: np.ndarray
    sonar_mounts: np.ndarray


class StepSettings(NamedTuple):
    """The fixed numbers of :func:`team_step`: ORCA's, goal seeking's and the drive's.

    Attributes:
        neighbor_dist: RVO2's neighbour distance.
        max_neighbors: RVO2's neighbour count.
        time_horizon: Robot-robot horizon, seconds.
        time_horizon_obst: Wall horizon, seconds.
        slowdown: Preferred speed falls linearly inside this remaining distance.
        route: Steer along routes around the known wall ends.
        engage: Routing starts within the ORCA radius plus this of a wall.
        dt: Control step, seconds.
        omni: Omnidirectional drive (else differential, with the close-quarters guards).
    """

    neighbor_dist: float
    max_neighbors: int
    time_horizon: float
    time_horizon_obst: float
    slowdown: float
    route: bool
    engage: float
    dt: float
    omni: bool


@njit(cache=True)
def seek_preferences(rows: TeamRows, walls: np.ndarray, s: StepSettings) -> np.ndarray:
    """Goal-seeking preferred velocities ``(n, 2)``, routed round the known wall ends if on.

    :func:`~corca_env.policies.goal_seek.seek_or_route_row` per row, as ORCA's team kernel,
    the route nodes one ORCA radius beyond the wall ends.
    """
    r = rows
    prefs = np.empty((r.positions.shape[0], 2))
    for i in range(r.positions.shape[0]):
        prefs[i, 0], prefs[i, 1] = seek_or_route_row(
            r.positions[i], r.goals[i], walls, r.walls_near[i], r.radii[i], r.robot_radii[i],
            s.engage, r.plan_speeds[i], s.slowdown, s.route,
        )  # fmt: skip
    return prefs


@njit(cache=True)
def step_rows(
    rows: TeamRows, world: World, s: StepSettings, on: RuleFlags, c: RuleConstants, state: RuleState
) -> tuple[np.ndarray, np.ndarray]:
    """One C-ORCA team step: goal seeking, :func:`corca_velocities`, tracking, guards.

    Returns:
        ``(velocities (n, 2), actions (n, 2))``: the new world-frame velocities and the
        normalized drive actions, guarded in close quarters on ``diff``.
    """
    r = rows
    team = Team(
        r.positions, r.velocities, r.goals, r.headings, r.at_goal,
        seek_preferences(r, world.segments, s), r.plan_speeds, r.radii, r.robot_radii,
        r.squeeze_radii, r.squeeze_cuts,
    )  # fmt: skip
    orca = OrcaSettings(s.neighbor_dist, s.max_neighbors, s.time_horizon, s.time_horizon_obst)
    new = corca_velocities(team, r.neighbors, r.counts, world, orca, s.dt, on, c, state)
    actions = track_rows(
        new, r.headings, r.max_speeds, r.max_turn_rates, r.max_turn_accels, s.dt, s.omni,
        TURN_IN_PLACE_RAD, HEADING_STEPS,
    )  # fmt: skip
    if not s.omni:
        motion = Motion(
            r.headings, r.turn_rates, r.max_accels, r.max_turn_accels, r.max_speeds,
            r.max_turn_rates, r.footprints,
        )  # fmt: skip
        brake_rows = (r.neighbors, r.counts)
        if on.echo_brake_guard and on.brake_guard:
            brake_rows = echo_obstacles(
                r.neighbors, r.counts, r.sonar_ranges, r.sonar_mounts, r.positions, r.headings,
                world.segments, c,
            )  # fmt: skip
        actions = guard_close_quarters(
            actions, new, motion, r.neighbors, r.counts, s.dt, on, brake_rows
        )
    return new, actions


@njit(cache=True)
def team_step(
    rows: tuple[np.ndarray, ...],
    world: tuple[np.ndarray, ...],
    settings: tuple[float, int, float, float, float, bool, float, float, bool],
    on: tuple[bool, ...],
    c: tuple[float, ...],
    state: tuple[np.ndarray, ...],
    out: np.ndarray,
) -> None:
    """:func:`step_rows` with each named tuple passed as a plain one, in field order.

    numba types a named-tuple argument in Python, several microseconds per tuple and call; a
    plain tuple is typed in C. The named tuples are rebuilt here, inside the compiled code,
    where that costs nothing; the state arrays are the caller's, updated in place. Writes
    the velocities to ``out[0]`` and the actions to ``out[1]`` (``(2, n, 2)``).
    """
    new, actions = step_rows(
        TeamRows(*rows), World(*world), StepSettings(*settings), RuleFlags(*on),
        RuleConstants(*c), RuleState(*state),
    )  # fmt: skip
    out[0] = new
    out[1] = actions
