"""Turn a desired world-frame velocity into the env's normalized action, for either drive.

Env action semantics: on ``omni`` the action ``a`` is the body-frame velocity
``a * max_speed_mps``; on ``diff`` it is ``(v, w) = (a0 * max_speed_mps, a1 * max_turn_rate_radps)``
with ``v`` forward and ``w`` counter-clockwise. On ``diff`` a holonomic velocity ``u`` is tracked
by turning towards it (in place while the heading error exceeds ``turn_in_place_rad``) and driving
at ``|u| cos(error)``, as in NH-ORCA / navground: the planner's disc is enlarged by the tracking
error this causes (:func:`tracking_error_bound`). The turn rate is capped so that the robot can
still brake to a stop at the wanted heading under its angular acceleration bound: without the
cap a full-rate turn overshoots by up to 36 degrees and swings back, sweeping the footprint's
corners about.
"""

from __future__ import annotations

import math
from typing import TypeVar

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from corca_env.data_types import RobotObservation

FloatArray = TypeVar("FloatArray", float, np.ndarray)

TURN_IN_PLACE_RAD = math.radians(60.0)
"""Heading errors above this are first removed by turning in place."""

HEADING_STEPS = 2.0
"""The heading error is commanded away over this many control steps (``w = err / (k dt)``)."""


def tracking_error_bound(max_speed_mps: FloatArray, dt_s: float) -> FloatArray:
    """Largest one-step position error of the ``diff`` tracking controller, metres.

    Over one control step the holonomic plan moves ``u dt``. The controller drives forward at
    ``|u| cos(err)`` (or 0 when turning in place) while turning towards ``u`` without overshoot
    (``w dt = err / k`` with ``k >= 1``), so its displacement has length ``L <= |u| dt cos(err)``
    and lies within ``|err|`` of ``u``'s direction. The distance between the two displacements is
    convex in ``L`` and so largest at an end: ``|u| dt sin|err|`` (driving) or ``|u| dt``
    (turning in place); both are at most ``max_speed * dt``. ORCA replans from the true state
    every step, so the error never accumulates beyond one step. Enlarging a robot's ORCA radius
    by this bound covers its own tracking error (NH-ORCA's effective radius); covering two
    neighbours both at their worst case at once needs twice the bound. The bound is kinematic:
    it assumes the env reaches the commanded ``(v, w)`` within the step (acceleration limits
    add lag on top).

    Args:
        max_speed_mps: Speed limit of the robot (or an array of them).
        dt_s: Control step.
    """
    return max_speed_mps * dt_s


def velocity_to_action(
    velocity_world: ArrayLike,
    observation: RobotObservation,
    turn_in_place_rad: float = TURN_IN_PLACE_RAD,
    heading_steps: float = HEADING_STEPS,
) -> np.ndarray:
    """Normalized action in ``[-1, 1]^2`` that tracks ``velocity_world`` on the robot's drive.

    One robot's row of :func:`velocities_to_actions` (see there for the control law).

    Args:
        velocity_world: Desired velocity, world frame, m/s.
        observation: The robot's own observation (heading, limits, drive, control step).
        turn_in_place_rad: Heading error above which the robot turns in place.
        heading_steps: Control steps over which the heading error is commanded away (>= 1).

    Raises:
        ValueError: On an unknown drive.
    """
    actions = velocities_to_actions(
        np.asarray(velocity_world, dtype=np.float64).reshape(1, 2),
        np.array([observation.heading_rad]),
        np.array([observation.max_speed_mps]),
        np.array([observation.max_turn_rate_radps]),
        np.array([observation.max_turn_accel_radps2]),
        observation.dt_s,
        observation.drive,
        turn_in_place_rad,
        heading_steps,
    )
    return actions[0]


DRIVES = ("diff", "omni")
"""The drive models: skid-steer ``(v, w)`` and holonomic body-frame ``(vx, vy)``."""


def check_drive(drive: str) -> None:
    """Raise ``ValueError`` naming ``drive`` unless it is one of :data:`DRIVES`."""
    if drive not in DRIVES:
        raise ValueError(f"drive={drive!r} is not allowed: expected 'diff' or 'omni'")


def velocities_to_actions(
    velocities_world: np.ndarray,
    headings_rad: np.ndarray,
    max_speeds_mps: np.ndarray,
    max_turn_rates_radps: np.ndarray,
    max_turn_accels_radps2: np.ndarray,
    dt_s: float,
    drive: str,
    turn_in_place_rad: float = TURN_IN_PLACE_RAD,
    heading_steps: float = HEADING_STEPS,
) -> np.ndarray:
    """Normalized actions ``(n, 2)`` tracking each row's desired world-frame velocity.

    ``omni``: the velocity rotated into the body frame, divided by the speed limit and clipped
    to the unit disc. ``diff``: zero for a zero velocity; otherwise
    ``w = clip(err / (heading_steps * dt), +-min(max_turn_rate, sqrt(2 max_turn_accel |err|)))``
    with ``err`` the heading error in ``[-pi, pi)`` (the square root is the fastest turn that can
    still brake to a stop at the wanted heading), and ``v = 0`` if ``|err| > turn_in_place_rad``
    else ``min(|u| cos(err), max_speed)`` (never backwards). Rows are independent.

    Raises:
        ValueError: On an unknown drive.
    """
    check_drive(drive)
    return np.asarray(
        track_rows(
            np.ascontiguousarray(velocities_world, dtype=np.float64),
            np.ascontiguousarray(headings_rad, dtype=np.float64),
            np.ascontiguousarray(max_speeds_mps, dtype=np.float64),
            np.ascontiguousarray(max_turn_rates_radps, dtype=np.float64),
            np.ascontiguousarray(max_turn_accels_radps2, dtype=np.float64),
            float(dt_s),
            drive == "omni",
            float(turn_in_place_rad),
            float(heading_steps),
        )
    )


@njit(cache=True)
def track_rows(
    velocities: np.ndarray,
    headings: np.ndarray,
    max_speeds: np.ndarray,
    max_turn_rates: np.ndarray,
    max_turn_accels: np.ndarray,
    dt_s: float,
    omni: bool,
    turn_in_place_rad: float,
    heading_steps: float,
) -> np.ndarray:
    """:func:`track_row` for every row: the compiled body of :func:`velocities_to_actions`."""
    actions = np.zeros((velocities.shape[0], 2))
    for i in range(velocities.shape[0]):
        actions[i, 0], actions[i, 1] = track_row(
            velocities[i, 0], velocities[i, 1], headings[i], max_speeds[i], max_turn_rates[i],
            max_turn_accels[i], dt_s, omni, turn_in_place_rad, heading_steps,
        )  # fmt: skip
    return actions


@njit(cache=True)
def track_row(
    ux: float,
    uy: float,
    heading: float,
    max_speed: float,
    max_turn_rate: float,
    max_turn_accel: float,
    dt_s: float,
    omni: bool,
    turn_in_place_rad: float,
    heading_steps: float,
) -> tuple[float, float]:
    """One robot's normalized action for the desired velocity ``(ux, uy)`` (the law above)."""
    if omni:
        c, s = math.cos(heading), math.sin(heading)
        bx, by = (c * ux + s * uy) / max_speed, (-s * ux + c * uy) / max_speed
        norm = max(math.hypot(bx, by), 1.0)
        return bx / norm, by / norm
    speed = math.hypot(ux, uy)
    if speed == 0.0:
        return 0.0, 0.0
    err = (math.atan2(uy, ux) - heading + math.pi) % (2.0 * math.pi) - math.pi
    brake = math.sqrt(2.0 * max_turn_accel * abs(err)) if err != 0.0 else 0.0
    cap = min(max_turn_rate, brake)
    turn = min(max(err / (heading_steps * dt_s), -cap), cap)
    forward = 0.0 if abs(err) > turn_in_place_rad else max(0.0, speed * math.cos(err))
    return min(forward, max_speed) / max_speed, turn / max_turn_rate
