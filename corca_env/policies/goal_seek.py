"""Goal seeking without avoidance: the preferred velocity every reference policy starts from."""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from corca_env.data_types import RobotObservation
from corca_env.policies.drive import velocity_to_action
from corca_env.policies.routing import route_target, route_targets


def preferred_velocity(
    position: ArrayLike, goal: ArrayLike, max_speed: float, slowdown_dist_m: float
) -> np.ndarray:
    """Full speed straight to the goal, slowing linearly inside ``slowdown_dist_m``, 0 at it.

    Args:
        position: Own position, world frame.
        goal: Goal position, world frame.
        max_speed: Cruise speed.
        slowdown_dist_m: Distance below which the speed is ``max_speed * dist / slowdown_dist_m``
            (0 = no slowdown).
    """
    return preferred_velocities(
        np.asarray(position, dtype=np.float64).reshape(1, 2),
        np.asarray(goal, dtype=np.float64).reshape(1, 2),
        np.array([max_speed], dtype=np.float64),
        slowdown_dist_m,
    )[0]


def preferred_velocities(
    positions: np.ndarray, goals: np.ndarray, max_speeds: np.ndarray, slowdown_dist_m: float
) -> np.ndarray:
    """:func:`preferred_velocity` for every row, ``(n, 2)`` (rows are independent)."""
    return np.asarray(
        _preferred(
            np.ascontiguousarray(positions, dtype=np.float64),
            np.ascontiguousarray(goals, dtype=np.float64),
            np.ascontiguousarray(max_speeds, dtype=np.float64),
            float(slowdown_dist_m),
        )
    )


@njit(cache=True)
def seek_row(
    dx: float, dy: float, max_speed: float, remaining: float, slowdown: float
) -> tuple[float, float]:
    """Velocity along ``(dx, dy)`` at ``max_speed``, slowing once ``remaining`` < ``slowdown``.

    The row law every goal seeker shares: straight (``remaining`` the distance) or along a route
    (``remaining`` the route length); ``(0, 0)`` at the target.
    """
    dist = math.hypot(dx, dy)
    if dist <= 0.0:
        return 0.0, 0.0
    speed = max_speed
    if remaining < slowdown:
        speed = max_speed * remaining / max(slowdown, 1e-300)
    return dx * (speed / dist), dy * (speed / dist)


@njit(cache=True)
def seek_or_route_row(
    position: np.ndarray,
    goal: np.ndarray,
    walls: np.ndarray,
    near: np.ndarray,
    offset: float,
    clearance: float,
    engage: float,
    speed: float,
    slowdown: float,
    route: bool,
) -> tuple[float, float]:
    """One robot's goal-seeking preferred velocity, towards its route target when ``route``.

    :func:`seek_row` straight to the goal, or towards
    :func:`~corca_env.policies.routing.route_target` (nodes ``offset`` beyond the ends of the
    known ``walls`` where ``near``, segments in view keeping ``clearance``, routing from
    ``offset + engage``) slowing over the route's length: the row law of the team kernels.
    """
    px, py = position[0], position[1]
    if route:
        tx, ty, length = route_target(position, goal, walls, near, offset, clearance, engage)
        return seek_row(tx - px, ty - py, speed, length, slowdown)
    dx, dy = goal[0] - px, goal[1] - py
    return seek_row(dx, dy, speed, math.hypot(dx, dy), slowdown)


@njit(cache=True)
def _preferred(
    positions: np.ndarray, goals: np.ndarray, max_speeds: np.ndarray, slowdown_dist_m: float
) -> np.ndarray:
    """Compiled body of :func:`preferred_velocities`."""
    out = np.zeros((positions.shape[0], 2))
    for i in range(positions.shape[0]):
        dx, dy = goals[i, 0] - positions[i, 0], goals[i, 1] - positions[i, 1]
        out[i, 0], out[i, 1] = seek_row(dx, dy, max_speeds[i], math.hypot(dx, dy), slowdown_dist_m)
    return out


def routed_velocities(
    positions: np.ndarray,
    goals: np.ndarray,
    max_speeds: np.ndarray,
    slowdown_dist_m: float,
    walls: np.ndarray,
    walls_near: np.ndarray,
    offsets: np.ndarray,
    clearances: np.ndarray,
    engage_m: float,
) -> np.ndarray:
    """:func:`preferred_velocities` steered around known wall ends (:mod:`.routing`).

    Towards each robot's route target; the slow-down uses the length of the route. Where the
    goal is in view this is exactly :func:`preferred_velocities`.

    Args:
        positions: ``(n, 2)``.
        goals: ``(n, 2)``.
        max_speeds: ``(n,)``.
        slowdown_dist_m: As in :func:`preferred_velocity`.
        walls: ``(W, 2, 2)`` the known wall map.
        walls_near: ``(n, W)`` bool, the walls each robot knows of.
        offsets: ``(n,)`` route node distance beyond wall ends.
        clearances: ``(n,)`` wall distance of a segment in view.
        engage_m: Routing starts within ``offsets + engage_m`` of a wall.
    """
    positions = np.ascontiguousarray(positions, dtype=np.float64)
    targets, lengths = route_targets(
        positions,
        np.ascontiguousarray(goals, dtype=np.float64),
        np.ascontiguousarray(walls, dtype=np.float64).reshape(-1, 4),
        np.ascontiguousarray(walls_near, dtype=np.bool_),
        np.ascontiguousarray(offsets, dtype=np.float64),
        np.ascontiguousarray(clearances, dtype=np.float64),
        float(engage_m),
    )
    speeds = np.ascontiguousarray(max_speeds, dtype=np.float64)
    return np.asarray(_toward(positions, targets, lengths, speeds, float(slowdown_dist_m)))


@njit(cache=True)
def _toward(
    positions: np.ndarray,
    targets: np.ndarray,
    lengths: np.ndarray,
    max_speeds: np.ndarray,
    slowdown_dist_m: float,
) -> np.ndarray:
    """Velocities towards ``targets``, slowing over the remaining route ``lengths``."""
    out = np.zeros((positions.shape[0], 2))
    for i in range(positions.shape[0]):
        dx, dy = targets[i, 0] - positions[i, 0], targets[i, 1] - positions[i, 1]
        out[i, 0], out[i, 1] = seek_row(dx, dy, max_speeds[i], lengths[i], slowdown_dist_m)
    return out


class GoalSeekPolicy:
    """Drives straight to the goal at the robot's speed limit, ignoring everything else.

    Args:
        slowdown_dist_m: Slow-down distance of :func:`preferred_velocity`.
    """

    def __init__(self, slowdown_dist_m: float = 1.0) -> None:
        if not slowdown_dist_m >= 0:
            raise ValueError(f"slowdown_dist_m={slowdown_dist_m!r}: expected a value >= 0")
        self.slowdown_dist_m = slowdown_dist_m

    def reset(self, seed: int | None = None) -> None:
        """Nothing to reset: the policy is stateless and deterministic."""

    def act(self, observation: RobotObservation) -> np.ndarray:
        """Normalized action tracking the preferred velocity on the robot's drive."""
        pref = preferred_velocity(
            observation.position_world,
            observation.goal_world,
            observation.max_speed_mps,
            self.slowdown_dist_m,
        )
        return velocity_to_action(pref, observation)
