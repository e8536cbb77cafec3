"""ORCA for ``n`` independent robots in one compiled call: goal seeking, ORCA, drive tracking.

Per row and from that row's inputs only: the planning speed and radius, the preferred velocity
(straight or routed around the known wall ends), the perceived neighbours made absolute, RVO2's
new velocity and the drive action. The same row functions as the step-by-step path
(:func:`~corca_env.policies.goal_seek.seek_row`,
:func:`~corca_env.policies.routing.route_target`,
:func:`~corca_env.policies.orca.velocity.compute_new_velocity`,
:func:`~corca_env.policies.drive.track_row`), in the same order, so the results are the same to
the bit; one call instead of five keeps the policy's cost near its kernel's.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from corca_env.policies.drive import HEADING_STEPS, TURN_IN_PLACE_RAD, track_row
from corca_env.policies.goal_seek import seek_or_route_row
from corca_env.policies.orca.velocity import compute_new_velocity


class TeamRows(NamedTuple):
    """The robots' own observations, one row each (all arrays float64 unless noted).

    Attributes:
        positions: ``(n, 2)`` world frame.
        velocities: ``(n, 2)`` world frame.
        headings: ``(n,)`` radians.
        goals: ``(n, 2)``.
        radii: ``(n,)`` robot radii.
        max_speeds: ``(n,)`` speed limits (the drive's).
        max_turn_rates: ``(n,)``.
        max_turn_accels: ``(n,)``.
        neighbors: ``(n, K, 5)`` perceived neighbours, rows ``(dx, dy, vx, vy, radius)`` with the
            offset relative to the robot.
        counts: ``(n,)`` int64, valid neighbour rows.
        walls: ``(W, 4)`` the known wall map.
        walls_near: ``(n, W)`` bool, the walls each robot knows of.
    """

    positions: np.ndarray
    velocities: np.ndarray
    headings: np.ndarray
    goals: np.ndarray
    radii: np.ndarray
    max_speeds: np.ndarray
    max_turn_rates: np.ndarray
    max_turn_accels: np.ndarray
    neighbors: np.ndarray
    counts: np.ndarray
    walls: np.ndarray
    walls_near: np.ndarray


class TeamSettings(NamedTuple):
    """ORCA's settings as the kernel reads them (a negative value: "take the robot's own").

    Attributes:
        plan_speed: Speed ORCA plans with (< 0: each robot's limit).
        plan_radius: Disc radius before the margins (< 0: each robot's radius).
        safety_margin: Added to every radius.
        diff_extra: Tracking margin on ``diff`` (< 0: one control step at the planning speed).
        slowdown: Preferred speed falls linearly inside this remaining distance.
        route: Steer along routes around the known wall ends.
        engage: Routing starts within the ORCA radius plus this of a wall.
        neighbor_dist: RVO2's neighbour distance.
        max_neighbors: RVO2's neighbour count.
        time_horizon: Robot-robot horizon, seconds.
        time_horizon_obst: Wall horizon, seconds.
        dt: Control step, seconds.
        omni: Omnidirectional drive (else differential).
    """

    plan_speed: float
    plan_radius: float
    safety_margin: float
    diff_extra: float
    slowdown: float
    route: bool
    engage: float
    neighbor_dist: float
    max_neighbors: int
    time_horizon: float
    time_horizon_obst: float
    dt: float
    omni: bool

    def plain(self) -> SettingsTuple:
        """The settings as the kernel takes them."""
        return (
            self.plan_speed, self.plan_radius, self.safety_margin, self.diff_extra,
            self.slowdown, self.route, self.engage, self.neighbor_dist, self.max_neighbors,
            self.time_horizon, self.time_horizon_obst, self.dt, self.omni,
        )  # fmt: skip


SettingsTuple = tuple[
    float, float, float, float, float, bool, float, float, int, float, float, float, bool
]
"""A :class:`TeamSettings` as the plain tuple the kernel takes."""


@njit(cache=True)
def team_velocities_and_actions(
    rows: tuple[np.ndarray, ...],
    prefs: np.ndarray,
    shares: np.ndarray,
    vertices: np.ndarray,
    links: np.ndarray,
    settings: SettingsTuple,
    out: np.ndarray,
) -> None:
    """Fill ``out[0]`` with ORCA's new velocities and ``out[1]`` with the drive actions.

    ``rows`` and ``settings`` are plain tuples in :class:`TeamRows` and :class:`TeamSettings`
    order (``tuple(TeamRows(...))``): numba reads a named tuple argument several times slower
    than a plain one, a few microseconds a call.

    Args:
        rows: The robots' own observations.
        prefs: ``(n, 2)`` preferred velocities, or ``(0, 2)`` to seek the goals.
        shares: ``(n, K)`` avoidance share per neighbour row, or ``(0, K)`` for RVO2's 0.5.
        vertices: The known walls' obstacle vertices.
        links: Their links.
        settings: ORCA's settings.
        out: ``(2, n, 2)``, written.
    """
    (
        positions, velocities, headings, goals, radii, max_speeds, max_turn_rates,
        max_turn_accels, perceived, counts, walls, walls_near,
    ) = rows  # fmt: skip
    (
        plan_speed, plan_radius, safety_margin, diff_extra, slowdown, route, engage,
        neighbor_dist, max_neighbors, time_horizon, time_horizon_obst, dt, omni,
    ) = settings  # fmt: skip
    pref = np.empty(2)
    for i in range(positions.shape[0]):
        px, py = positions[i, 0], positions[i, 1]
        speed = plan_speed if plan_speed >= 0.0 else max_speeds[i]
        radius = (plan_radius if plan_radius >= 0.0 else radii[i]) + safety_margin
        if not omni:
            radius = radius + (speed * dt if diff_extra < 0.0 else diff_extra)
        if prefs.shape[0] > 0:
            pref[0], pref[1] = prefs[i, 0], prefs[i, 1]
        else:
            pref[0], pref[1] = seek_or_route_row(
                positions[i], goals[i], walls, walls_near[i], radius, radii[i], engage, speed,
                slowdown, route,
            )  # fmt: skip
        count = counts[i]
        neighbors = perceived[i, :count].copy()
        for k in range(count):
            neighbors[k, 0] += px
            neighbors[k, 1] += py
        share = shares[i, :count] if shares.shape[0] > 0 else np.full(count, 0.5)
        vx, vy = compute_new_velocity(
            positions[i], velocities[i], pref, radius, speed, neighbors, share, vertices,
            links, neighbor_dist, max_neighbors, time_horizon, time_horizon_obst, dt,
        )  # fmt: skip
        out[0, i, 0], out[0, i, 1] = vx, vy
        out[1, i, 0], out[1, i, 1] = track_row(
            vx, vy, headings[i], max_speeds[i], max_turn_rates[i], max_turn_accels[i], dt, omni,
            TURN_IN_PLACE_RAD, HEADING_STEPS,
        )  # fmt: skip
