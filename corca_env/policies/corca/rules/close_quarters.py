"""Close-quarters guards: no turn sweeps the footprint into a neighbour, no drive outruns braking.

Robots that have come closer than their bounding discs allow (braking under the acceleration
bound, or squeezing) and then turn in place sweep their box corners through each other. A
perceived neighbour's bounding disc covers its footprint in any orientation, so a robot that
keeps its own footprint out of that disc (or at least no deeper in it) cannot turn into the
neighbour: no neighbour heading is needed. Instead of the refused turn the robot moves along
its own axis by the part of the wanted velocity that lies on it (forwards or backwards), which
is what a differential drive can do without turning and what opens the room the turn needs.
The brake guard caps the speed along the heading so that the robot, braking at its own
acceleration bound after this step, stops before its footprint reaches a perceived
neighbour's disc ahead, leaving room for that neighbour's own stop when it is coming closer
(it is taken to brake at the same bound: the robots are alike): ORCA plans as if velocities
changed at once, and its tracking margin covers one step of error, but a differential drive
that turns while it drives moves along its heading, and from 0.5 m/s it needs 0.25 m to stop.
Two robots that meet head-on need both their stops (0.5 m between them from 0.5 m/s each),
and on sonar they may first see each other only 1.5 m apart. The own footprint and
acceleration bounds come with the robot's own observation.

The echo brake guard (:func:`echo_obstacles`) adds the points the own sonar echoes from, where
neither a known wall nor a perceived neighbour's disc explains them, to what the brake guard
stops short of: on estimated perception a neighbour's disc may sit 0.2 m from where the robot
is, while a single ray's range is where its surface is.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from corca_env.geometry import point_segment_m
from corca_env.policies.corca.rules.base import RuleConstants, RuleFlags

SWEEP_SAMPLES = 4
"""Headings checked along a turn (its end and evenly before it)."""


class Motion(NamedTuple):
    """What the guards read of ``n`` robots' own motion and bounds (all from their observations).

    Attributes:
        headings: ``(n,)``.
        turn_rates: ``(n,)`` own turn rates now.
        accels: ``(n,)`` own linear-acceleration bounds.
        turn_accels: ``(n,)`` own turn-acceleration bounds.
        max_speeds: ``(n,)`` the speed limits that normalize ``v``.
        max_turn_rates: ``(n,)`` the turn-rate limits that normalize ``w``.
        footprints: ``(n, 4)`` own footprint boxes.
    """

    headings: np.ndarray
    turn_rates: np.ndarray
    accels: np.ndarray
    turn_accels: np.ndarray
    max_speeds: np.ndarray
    max_turn_rates: np.ndarray
    footprints: np.ndarray


@njit(cache=True)
def box_distance(footprint: np.ndarray, heading: float, rel_x: float, rel_y: float) -> float:
    """Distance from the own footprint at ``heading`` to a point, 0 inside.

    Args:
        footprint: ``(x_min, x_max, y_min, y_max)`` in the body frame.
        heading: Own heading, radians.
        rel_x: The point relative to the own centre of rotation, world frame.
        rel_y: Same.
    """
    c, s = math.cos(heading), math.sin(heading)
    bx, by = c * rel_x + s * rel_y, -s * rel_x + c * rel_y
    dx = max(footprint[0] - bx, 0.0, bx - footprint[1])
    dy = max(footprint[2] - by, 0.0, by - footprint[3])
    return math.hypot(dx, dy)


@njit(cache=True)
def sweeps_in(
    footprint: np.ndarray, heading: float, turn: float, neighbors: np.ndarray, count: int
) -> bool:
    """Whether turning by ``turn`` takes the footprint into a neighbour's disc, nearer its centre.

    Args:
        footprint: As in :func:`box_distance`.
        heading: Own heading now.
        turn: Heading change, radians (sampled at :data:`SWEEP_SAMPLES` points).
        neighbors: ``(k, 5)`` perceived neighbours, relative positions, radius in column 4.
        count: Valid rows of ``neighbors``.
    """
    for j in range(count):
        rx, ry, radius = neighbors[j, 0], neighbors[j, 1], neighbors[j, 4]
        before = box_distance(footprint, heading, rx, ry)
        for k in range(1, SWEEP_SAMPLES + 1):
            after = box_distance(footprint, heading + turn * k / SWEEP_SAMPLES, rx, ry)
            if after < radius and after < before - 1e-9:
                return True
    return False


@njit(cache=True)
def stopping_turn(rate: float, command: float, accel: float, dt: float) -> float:
    """Heading change if ``command`` is sent now and the robot then brakes to a stop.

    Args:
        rate: Own turn rate now, rad/s.
        command: Commanded turn rate, rad/s (reached at most ``accel * dt`` away from ``rate``).
        accel: Own turn-acceleration bound, rad/s².
        dt: Control step.
    """
    reached = min(max(command, rate - accel * dt), rate + accel * dt)
    return reached * dt + reached * abs(reached) / (2.0 * accel)


@njit(cache=True)
def guard_turns(
    actions: np.ndarray,
    velocities: np.ndarray,
    motion: Motion,
    neighbors: np.ndarray,
    counts: np.ndarray,
    dt: float,
) -> np.ndarray:
    """``diff`` actions with the turns that would sweep into a neighbour replaced by axis moves.

    A turn is refused when it, with the braking that must follow it (:func:`stopping_turn`),
    :func:`sweeps_in`; the robot then does not turn and drives along its heading at the wanted
    velocity's component on it (negative: backwards). Stateless: the next step decides afresh.

    Args:
        actions: ``(n, 2)`` normalized ``(v, w)`` actions from the drive tracker.
        velocities: ``(n, 2)`` the wanted world-frame velocities those actions track.
        motion: The robots' own motion and bounds.
        neighbors: ``(n, K, 5)`` perceived neighbours, relative positions, padded.
        counts: ``(n,)`` valid neighbour rows.
        dt: Control step.
    """
    m = motion
    out = actions.copy()
    for i in range(actions.shape[0]):
        command = actions[i, 1] * m.max_turn_rates[i]
        if command == 0.0:
            continue
        turn = stopping_turn(m.turn_rates[i], command, m.turn_accels[i], dt)
        if not sweeps_in(m.footprints[i], m.headings[i], turn, neighbors[i], counts[i]):
            continue
        heading = m.headings[i]
        along = velocities[i, 0] * math.cos(heading) + velocities[i, 1] * math.sin(heading)
        out[i, 0] = min(max(along / m.max_speeds[i], -1.0), 1.0)
        out[i, 1] = 0.0
    return out


@njit(cache=True)
def free_travel(
    footprint: np.ndarray,
    heading: float,
    sign: float,
    neighbors: np.ndarray,
    count: int,
    accel: float,
    dt: float,
) -> float:
    """How far the footprint can move along the heading before it touches a neighbour's disc.

    ``sign`` -1 is backwards; ``inf`` where no disc lies in the way. Only discs whose centre
    lies beyond the leading edge count: one beside the box gets no nearer while the box moves
    along its axis. A neighbour coming closer along the axis takes its stopping distance (one
    step, then braking at ``accel``) off the room.

    Args:
        footprint: ``(x_min, x_max, y_min, y_max)`` in the body frame.
        heading: Own heading, radians.
        sign: +1 forwards, -1 backwards.
        neighbors: ``(k, 5)`` perceived neighbours, relative positions, velocities in columns
            2-3, radius in column 4.
        count: Valid rows of ``neighbors``.
        accel: The braking bound assumed for the neighbours (the own one), m/s².
        dt: Control step.
    """
    lead = footprint[1] if sign > 0.0 else -footprint[0]
    half_width = 0.5 * (footprint[3] - footprint[2])
    middle = 0.5 * (footprint[3] + footprint[2])
    c, s = math.cos(heading), math.sin(heading)
    best = math.inf
    for j in range(count):
        rx, ry, radius = neighbors[j, 0], neighbors[j, 1], neighbors[j, 4]
        ahead = sign * (c * rx + s * ry)
        aside = max(abs(-s * rx + c * ry - middle) - half_width, 0.0)
        if ahead <= lead or aside >= radius:
            continue
        gap = ahead - lead - math.sqrt(radius * radius - aside * aside)
        closing = max(-sign * (c * neighbors[j, 2] + s * neighbors[j, 3]), 0.0)
        best = min(best, gap - closing * (dt + 0.5 * closing / accel))
    return best


@njit(cache=True)
def guard_brakes(
    actions: np.ndarray, motion: Motion, neighbors: np.ndarray, counts: np.ndarray, dt: float
) -> np.ndarray:
    """``diff`` actions with the speed along the heading capped to what can stop in time.

    The cap ``v`` solves ``v dt + v^2 / (2 a) = d`` for the :func:`free_travel` ``d``: one step
    at ``v``, then braking at ``a`` (an oncoming neighbour's stop already taken off ``d``).
    The turn command is left as it is.

    Args:
        actions: ``(n, 2)`` normalized ``(v, w)`` actions.
        motion: The robots' own motion and bounds.
        neighbors: ``(n, K, 5)`` perceived neighbours, relative positions, padded.
        counts: ``(n,)`` valid neighbour rows.
        dt: Control step.
    """
    m = motion
    out = actions.copy()
    for i in range(actions.shape[0]):
        speed = actions[i, 0] * m.max_speeds[i]
        if speed == 0.0:
            continue
        sign = 1.0 if speed > 0.0 else -1.0
        free = free_travel(
            m.footprints[i], m.headings[i], sign, neighbors[i], counts[i], m.accels[i], dt
        )
        if free == math.inf:
            continue
        a = m.accels[i]
        cap = a * (math.sqrt(dt * dt + 2.0 * max(free, 0.0) / a) - dt)
        if abs(speed) > cap:
            out[i, 0] = sign * cap / m.max_speeds[i]
    return out


@njit(cache=True)
def nearest_wall_m(x: float, y: float, walls: np.ndarray) -> float:
    """Distance from the point ``(x, y)`` to the nearest of the segments ``walls`` ``(W, 4)``."""
    best = math.inf
    for w in range(walls.shape[0]):
        best = min(best, point_segment_m(x, y, walls[w, 0], walls[w, 1], walls[w, 2], walls[w, 3]))
    return best


@njit(cache=True)
def explained(x: float, y: float, neighbors: np.ndarray, count: int, tol: float) -> bool:
    """Whether the relative point ``(x, y)`` is in a perceived neighbour's disc, within ``tol``."""
    for j in range(count):
        dx, dy = x - neighbors[j, 0], y - neighbors[j, 1]
        if dx * dx + dy * dy <= (neighbors[j, 4] + tol) ** 2:
            return True
    return False


@njit(cache=True)
def echo_obstacles(
    neighbors: np.ndarray,
    counts: np.ndarray,
    ranges: np.ndarray,
    mounts: np.ndarray,
    positions: np.ndarray,
    headings: np.ndarray,
    walls: np.ndarray,
    c: RuleConstants,
) -> tuple[np.ndarray, np.ndarray]:
    """Each robot's perceived neighbours, then a standing disc per echo that nothing explains.

    An echo's point is its transducer's mount plus the range along the transducer's heading
    (the axis, for a cone: its echo may come from anywhere in the cone); readings beyond
    ``echo_range_m`` are left out (far past any stopping distance). An echo off a known
    wall (within ``echo_wall_tol_m``; ORCA keeps clear of the walls) or inside a perceived
    neighbour's disc (within ``echo_disc_tol_m``; the brake guard already stops short of the
    disc) adds nothing; any other is something perception placed wrong or missed, and becomes
    a disc of radius ``echo_margin_m``. On exact perception with the single ray every echo is
    explained, so the guard changes nothing there.

    Args:
        neighbors: ``(n, K, 5)`` perceived neighbours, padded.
        counts: ``(n,)`` valid neighbour rows.
        ranges: ``(n, B)`` own sonar ranges.
        mounts: ``(B, 3)`` transducer poses ``(x, y, heading)`` in the body frame.
        positions: ``(n, 2)`` own positions (to place echoes against the known walls).
        headings: ``(n,)`` own headings.
        walls: ``(W, 4)`` the known walls.
        c: Rule constants (margin and tolerances).

    Returns:
        ``(table (n, K + B, 5), counts (n,))`` in the layout of ``neighbors``.
    """
    n, k, beams = neighbors.shape[0], neighbors.shape[1], mounts.shape[0]
    table = np.zeros((n, k + beams, 5))
    total = np.empty(n, dtype=np.int64)
    axes = np.empty((beams, 2))  # the transducers' body-frame axes, the same for every robot
    for b in range(beams):
        axes[b, 0], axes[b, 1] = math.cos(mounts[b, 2]), math.sin(mounts[b, 2])
    for i in range(n):
        m = counts[i]
        table[i, :m] = neighbors[i, :m]
        ch, sh = math.cos(headings[i]), math.sin(headings[i])
        row = m
        for b in range(beams):
            if ranges[i, b] > c.echo_range_m:
                continue
            bx = mounts[b, 0] + ranges[i, b] * axes[b, 0]
            by = mounts[b, 1] + ranges[i, b] * axes[b, 1]
            rx, ry = ch * bx - sh * by, sh * bx + ch * by
            if (
                explained(rx, ry, neighbors[i], m, c.echo_disc_tol_m)
                or nearest_wall_m(positions[i, 0] + rx, positions[i, 1] + ry, walls)
                <= c.echo_wall_tol_m
            ):
                continue
            table[i, row, 0], table[i, row, 1], table[i, row, 4] = rx, ry, c.echo_margin_m
            row += 1
        total[i] = row
    return table, total


@njit(cache=True)
def guard_close_quarters(
    actions: np.ndarray,
    velocities: np.ndarray,
    motion: Motion,
    neighbors: np.ndarray,
    counts: np.ndarray,
    dt: float,
    on: RuleFlags,
    brake_rows: tuple[np.ndarray, np.ndarray],
) -> np.ndarray:
    """``diff`` actions ``(n, 2)`` through the switched-on guards.

    The turn guard first (it may replace a turn by a move along the axis), then the brake guard
    (which caps that move too). Arguments as in :func:`guard_turns`; ``on`` the rule switches;
    ``brake_rows`` the ``(neighbors, counts)`` the brake guard stops short of (with the echo
    brake guard :func:`echo_obstacles`, else the perceived neighbours again).
    """
    if on.turn_guard:
        actions = guard_turns(actions, velocities, motion, neighbors, counts, dt)
    if on.brake_guard:
        actions = guard_brakes(actions, motion, brake_rows[0], brake_rows[1], dt)
    return actions
