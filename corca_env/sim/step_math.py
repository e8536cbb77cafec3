"""Per-step arithmetic of the simulation core, compiled: goal progress, arrivals, reward terms.

The core's bookkeeping is a few dozen tiny array operations per control step; as numpy calls
their dispatch cost more than the physics. These kernels do the same arithmetic in the same
order (bit-identical results) in one call each.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np


def goal_progress(
    poses: np.ndarray,
    goals: np.ndarray,
    previous_m: np.ndarray,
    parked: np.ndarray,
    active: np.ndarray,
    tolerance_m: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Goal distances, progress towards the goal and arrivals of every robot after a step.

    Args:
        poses: ``(N, 3)`` rows ``(x, y, heading)``.
        goals: ``(N, 2)`` current goals.
        previous_m: ``(N,)`` goal distances before the step.
        parked: ``(N,)`` robots parked at their final goal (no progress, no new arrival).
        active: ``(N,)`` robots still in play.
        tolerance_m: Arrival radius.

    Returns:
        ``(distances_m, progress_m, arrived, arrivals)``: three ``(N,)`` fresh arrays and the
        number of arrivals.
    """
    n = len(poses)
    lengths = np.empty((2, n))  # allocated here: arrays a kernel returns cost more to hand back
    arrived = np.empty(n, dtype=bool)
    arrivals = _goal_progress(
        poses, goals, previous_m, parked, active, tolerance_m, lengths, arrived
    )
    return lengths[0], lengths[1], arrived, arrivals


@numba.njit(cache=True)
def _goal_progress(
    poses: np.ndarray,
    goals: np.ndarray,
    previous_m: np.ndarray,
    parked: np.ndarray,
    active: np.ndarray,
    tolerance_m: float,
    lengths: np.ndarray,
    arrived: np.ndarray,
) -> int:
    """Compiled body of :func:`goal_progress`, filling ``lengths`` and ``arrived``.

    The rows of ``lengths`` are the distances and the progress; returns the arrivals' count.
    """
    arrivals = 0
    for i in range(poses.shape[0]):
        d = math.hypot(goals[i, 0] - poses[i, 0], goals[i, 1] - poses[i, 1])
        moving = active[i] and not parked[i]
        lengths[0, i] = d
        lengths[1, i] = previous_m[i] - d if moving else 0.0
        arrived[i] = moving and d <= tolerance_m
        arrivals += arrived[i]
    return arrivals


ONCOMING_COS = -0.5
"""Two robots face each other when the cosine between their headings is below this (120 deg)."""


@numba.njit(cache=True)
def passing_side(
    poses: np.ndarray, in_play: np.ndarray, range_m: float, lane_m: float
) -> np.ndarray:
    """Unweighted passing-side term of every robot: oncoming robots on its right count +1.

    For each robot ``i`` in play and each robot ``j`` in play ahead of it (along ``i``'s
    heading), facing it (:data:`ONCOMING_COS`) and nearer than ``range_m``, adds
    ``clip(-lateral / lane_m, -1, 1) * (1 - distance / range_m)``, where ``lateral`` is ``j``'s
    offset to ``i``'s left. Left-hand traffic: oncoming robots belong on the right. Headings,
    not velocities, so that two robots stopped face to face on the wrong side still count.

    Args:
        poses: ``(N, 3)`` rows ``(x, y, heading)``.
        in_play: ``(N,)`` robots the term applies to and counts (in play, not parked).
        range_m: Neighbours at or beyond this distance do not count.
        lane_m: Lateral offset at which a neighbour counts fully.

    Returns:
        ``(N,)`` sums; 0 where no robot is oncoming.
    """
    n = poses.shape[0]
    out = np.zeros(n)
    for i in range(n):
        if not in_play[i]:
            continue
        hx, hy = math.cos(poses[i, 2]), math.sin(poses[i, 2])
        for j in range(n):
            if j == i or not in_play[j]:
                continue
            dx, dy = poses[j, 0] - poses[i, 0], poses[j, 1] - poses[i, 1]
            distance = math.hypot(dx, dy)
            facing = hx * math.cos(poses[j, 2]) + hy * math.sin(poses[j, 2]) < ONCOMING_COS
            if distance >= range_m or hx * dx + hy * dy <= 0.0 or not facing:
                continue
            lateral = hx * dy - hy * dx
            side = min(max(-lateral / lane_m, -1.0), 1.0)
            out[i] += side * (1.0 - distance / range_m)
    return out


@numba.njit(cache=True)
def clearance_deficit(sonar_m: np.ndarray, in_play: np.ndarray, clearance_m: float) -> np.ndarray:
    """Unweighted clearance term of every robot: how far its nearest echo is inside ``clearance_m``.

    ``1 - nearest / clearance_m`` where the nearest of the robot's sonar ranges is below
    ``clearance_m``, else 0: a dense warning ahead of a contact, from the robot's own sensing
    (walls and robots alike), in the manner of CrowdNav's discomfort distance.

    Args:
        sonar_m: ``(N, 16)`` sonar ranges, metres (measured from the transducers, on the body).
        in_play: ``(N,)`` robots the term applies to (in play, not parked).
        clearance_m: Echoes nearer than this count.

    Returns:
        ``(N,)`` values in ``[0, 1)``; 0 where every echo is at least ``clearance_m`` away.
    """
    n = sonar_m.shape[0]
    out = np.zeros(n)
    for i in range(n):
        if not in_play[i]:
            continue
        nearest = sonar_m[i, 0]
        for k in range(1, sonar_m.shape[1]):
            nearest = min(nearest, sonar_m[i, k])
        if nearest < clearance_m:
            out[i] = 1.0 - nearest / clearance_m
    return out


FINISH_CODES = {"park": 0, "hold": 0, "remove": 1, "roam": 2}
"""``finish_mode`` as the integer that :func:`step_outcome` takes (``hold`` ends as ``park``)."""


class StepOutcome(NamedTuple):
    """Weighted reward terms and end flags of one step (see :func:`step_outcome`).

    Attributes:
        terms: ``(N, K)`` weighted reward terms.
        rewards: ``(N,)`` their sums, in term order (a zero term changes no bit of the total).
        terminated: ``(N,)`` bool.
        truncated: ``(N,)`` bool, never together with ``terminated``.
        halted: ``(N,)`` bool.
        in_deadlock: ``(N,)`` bool.
        in_group_stall: ``(N,)`` bool.
        collided: ``(N,)`` bool, a contact began this step.
        ended: Some robot terminated or truncated.
    """

    terms: np.ndarray
    rewards: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray
    halted: np.ndarray
    in_deadlock: np.ndarray
    in_group_stall: np.ndarray
    collided: np.ndarray
    ended: bool


class StepMasks(NamedTuple):
    """The ``(N,)`` per-robot flags :func:`step_outcome` reads.

    Attributes:
        arrived: Arrivals this step.
        halted: The monitor's halt flags.
        in_deadlock: The monitor's deadlock flags.
        in_group_stall: In a group of stalled robots.
        acted: Robots that were live agents for the step.
        parked: Robots parked after the step's arrivals.
    """

    arrived: np.ndarray
    halted: np.ndarray
    in_deadlock: np.ndarray
    in_group_stall: np.ndarray
    acted: np.ndarray
    parked: np.ndarray


def step_outcome(
    unweighted: np.ndarray,
    weights: np.ndarray,
    masks: StepMasks,
    contacts: np.ndarray,
    finish_code: int,
    out_of_time: bool,
) -> StepOutcome:
    """Weighted reward terms and end flags of one step; rows of robots that did not act are zero.

    Args:
        unweighted: ``(K, N)`` reward terms before weighting, one row per term
            (:data:`corca_env.sim.rewards.REWARD_TERMS` order).
        weights: ``(K,)`` the weights of the terms, same order.
        masks: The step's per-robot flags.
        contacts: ``(N,)`` contacts begun this step.
        finish_code: :data:`FINISH_CODES` of the finish mode (``park`` ends everyone together
            once all are parked, ``remove`` ends each robot on arrival, ``roam`` never).
        out_of_time: The step reached the time limit (live robots not terminated truncate).

    Returns:
        The weighted terms, their sums and the flags (fresh arrays).
    """
    k_terms, n = unweighted.shape
    terms = np.zeros((n, k_terms))
    rewards = np.zeros(n)
    flags = np.zeros((6, n), dtype=bool)
    ended = _step_outcome(
        unweighted, weights, tuple(masks), contacts, finish_code, out_of_time,
        (terms, rewards, flags),
    )  # fmt: skip
    return StepOutcome(  # rows by index: unpacking the array costs half as much again
        terms, rewards, flags[0], flags[1], flags[2], flags[3], flags[4], flags[5], ended
    )


@numba.njit(cache=True)
def _step_outcome(
    unweighted: np.ndarray,
    weights: np.ndarray,
    masks: tuple[np.ndarray, ...],
    contacts: np.ndarray,
    finish_code: int,
    out_of_time: bool,
    out: tuple[np.ndarray, np.ndarray, np.ndarray],
) -> bool:
    """Compiled body of :func:`step_outcome`, filling the zeroed ``out``; whether any robot ended.

    ``masks`` are the six :class:`StepMasks` as a plain tuple, ``out`` is ``(terms, rewards, flags
    (6, N))``, the flags' rows in :class:`StepOutcome` order.
    """
    arrived, halted, in_deadlock, in_group_stall, acted, parked = masks
    terms, rewards, flags = out
    k_terms, n = unweighted.shape
    all_parked = True
    for i in range(n):
        all_parked = all_parked and parked[i]
    ended = False
    for i in range(n):
        if not acted[i]:
            continue
        total = 0.0
        for k in range(k_terms):
            terms[i, k] = unweighted[k, i] * weights[k]
            total += terms[i, k]
        rewards[i] = total
        terminated = (finish_code == 0 and all_parked) or (finish_code == 1 and arrived[i])
        flags[0, i] = terminated
        flags[1, i] = out_of_time and not terminated
        flags[2, i] = halted[i]
        flags[3, i] = in_deadlock[i]
        flags[4, i] = in_group_stall[i]
        flags[5, i] = contacts[i] > 0
        ended = ended or flags[0, i] or flags[1, i]
    return ended
