"""Per-step arithmetic of the env adapter, compiled: goal progress, arrivals and reward terms.

The env's bookkeeping is a few dozen tiny array operations per control step; as numpy calls
their dispatch cost more than the physics. These kernels do the same arithmetic in the same
order (bit-identical results) in one call each.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True)
def goal_progress(
    poses: np.ndarray,
    goals: np.ndarray,
    previous_m: np.ndarray,
    parked: np.ndarray,
    active: np.ndarray,
    tolerance_m: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Goal distances, progress towards the goal and arrivals of every robot after a step.

    Args:
        poses: ``(N, 3)`` rows ``(x, y, heading)``.
        goals: ``(N, 2)`` current goals.
        previous_m: ``(N,)`` goal distances before the step.
        parked: ``(N,)`` robots parked at their final goal (no progress, no new arrival).
        active: ``(N,)`` robots still in play.
        tolerance_m: Arrival radius.

    Returns:
        ``(distances_m, progress_m, arrived)``, each ``(N,)``.
    """
    n = poses.shape[0]
    distances = np.empty(n)
    progress = np.empty(n)
    arrived = np.empty(n, dtype=np.bool_)
    for i in range(n):
        d = math.hypot(goals[i, 0] - poses[i, 0], goals[i, 1] - poses[i, 1])
        moving = active[i] and not parked[i]
        distances[i] = d
        progress[i] = previous_m[i] - d if moving else 0.0
        arrived[i] = moving and d <= tolerance_m
    return distances, progress, arrived


@numba.njit(cache=True)
def reward_terms(
    progress_m: np.ndarray,
    arrived: np.ndarray,
    contacts: np.ndarray,
    halted: np.ndarray,
    acted: np.ndarray,
    weights: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Weighted reward terms ``(N, 5)`` (progress, arrival, collision, time, halt) and their sums.

    Rows of robots that did not act are zero.
    """
    n = progress_m.shape[0]
    terms = np.zeros((n, 5))
    rewards = np.zeros(n)
    for i in range(n):
        if not acted[i]:
            continue
        terms[i, 0] = progress_m[i] * weights[0]
        terms[i, 1] = arrived[i] * weights[1]
        terms[i, 2] = contacts[i] * weights[2]
        terms[i, 3] = weights[3]
        terms[i, 4] = halted[i] * weights[4]
        total = -0.0  # numpy's start value for short sums: the same bits as terms.sum(1)
        for k in range(5):
            total += terms[i, k]
        rewards[i] = total
    return terms, rewards
