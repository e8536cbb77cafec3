"""Turn a desired world-frame velocity into the env's normalized action, for either drive.

Env action semantics: on ``omni`` the action ``a`` is the body-frame velocity
``a * max_speed_mps``; on ``diff`` it is ``(v, w) = (a0 * max_speed_mps, a1 * max_turn_rate_radps)``
with ``v`` forward and ``w`` counter-clockwise. On ``diff`` a holonomic velocity ``u`` is tracked
by turning towards it (in place while the heading error exceeds ``turn_in_place_rad``) and driving
at ``|u| cos(error)``, as in NH-ORCA / navground: the planner's disc is enlarged by the tracking
error this causes (:func:`tracking_error_bound`).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from corca_env.data_types import RobotObservation

TURN_IN_PLACE_RAD = math.radians(60.0)
"""Heading errors above this are first removed by turning in place."""

HEADING_STEPS = 2.0
"""The heading error is commanded away over this many control steps (``w = err / (k dt)``)."""


def wrap_angle(angle: float) -> float:
    """Angle wrapped into ``[-pi, pi)``."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def tracking_error_bound(max_speed_mps: float, dt_s: float) -> float:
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
        max_speed_mps: Speed limit of the robot.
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

    ``omni``: the velocity rotated into the body frame, divided by ``max_speed_mps`` and clipped
    to the unit disc. ``diff``: zero for a zero velocity; otherwise
    ``w = clip(err / (heading_steps * dt), +-max_turn_rate)`` with ``err`` the heading error in
    ``[-pi, pi)``, and ``v = 0`` if ``|err| > turn_in_place_rad`` else
    ``min(|u| cos(err), max_speed)`` (never backwards).

    Args:
        velocity_world: Desired velocity, world frame, m/s.
        observation: The robot's own observation (heading, limits, drive, control step).
        turn_in_place_rad: Heading error above which the robot turns in place.
        heading_steps: Control steps over which the heading error is commanded away (>= 1).

    Raises:
        ValueError: On an unknown drive.
    """
    ux, uy = (float(c) for c in np.asarray(velocity_world, dtype=np.float64))
    heading = observation.heading_rad
    max_speed = observation.max_speed_mps
    if observation.drive == "omni":
        c, s = math.cos(heading), math.sin(heading)
        ax = (c * ux + s * uy) / max_speed
        ay = (-s * ux + c * uy) / max_speed
        norm = math.hypot(ax, ay)
        if norm > 1.0:
            ax, ay = ax / norm, ay / norm
        return np.array([ax, ay])
    if observation.drive != "diff":
        raise ValueError(f"drive={observation.drive!r}: expected 'diff' or 'omni'")
    speed = math.hypot(ux, uy)
    if speed == 0.0:
        return np.zeros(2)
    err = wrap_angle(math.atan2(uy, ux) - heading)
    max_turn = observation.max_turn_rate_radps
    turn = min(max(err / (heading_steps * observation.dt_s), -max_turn), max_turn)
    forward = 0.0 if abs(err) > turn_in_place_rad else max(0.0, speed * math.cos(err))
    return np.array([min(forward, max_speed) / max_speed, turn / max_turn])
