"""Reward terms by name: each a kernel over the step's arrays, weighted by the same name.

:data:`REWARD_KERNELS` maps a term's name (a field of :class:`~corca_env.config.RewardConfig`)
to the function that computes it unweighted for every robot; a term whose weight is 0 is not
computed. A new term is one entry here and one weight field of the config.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from corca_env.config import RewardConfig
from corca_env.sim.step_math import clearance_deficit, passing_side


class RewardInputs(NamedTuple):
    """What the reward terms of one step are computed from (all ``(N,)`` unless stated).

    Attributes:
        progress_m: Progress towards the goal this step.
        arrived: Arrivals this step.
        contacts: Contacts begun this step.
        halted: The monitor's halt flags.
        touching: In contact with another robot after the step.
        in_play: Robots in play and not parked.
        poses: ``(N, 3)`` poses after the step.
        sonar_m: ``(N, 16)`` sonar ranges after the step.
    """

    progress_m: np.ndarray
    arrived: np.ndarray
    contacts: np.ndarray
    halted: np.ndarray
    touching: np.ndarray
    in_play: np.ndarray
    poses: np.ndarray
    sonar_m: np.ndarray


RewardKernel = Callable[[RewardInputs, RewardConfig], np.ndarray]


def _progress(x: RewardInputs, c: RewardConfig) -> np.ndarray:
    return x.progress_m


def _arrival(x: RewardInputs, c: RewardConfig) -> np.ndarray:
    return x.arrived


def _collision(x: RewardInputs, c: RewardConfig) -> np.ndarray:
    return x.contacts


def _time(x: RewardInputs, c: RewardConfig) -> np.ndarray:
    return _ones(len(x.progress_m))


@functools.cache
def _ones(n: int) -> np.ndarray:
    """A read-only row of ``n`` ones, made once (``np.ones`` costs more than the whole term)."""
    ones = np.ones(n)
    ones.flags.writeable = False
    return ones


def _halt(x: RewardInputs, c: RewardConfig) -> np.ndarray:
    return x.halted


def _passing(x: RewardInputs, c: RewardConfig) -> np.ndarray:
    return passing_side(x.poses, x.in_play, c.passing_range_m, c.passing_lane_m)


def _clearance(x: RewardInputs, c: RewardConfig) -> np.ndarray:
    return clearance_deficit(x.sonar_m, x.in_play, c.clearance_m)


def _touching(x: RewardInputs, c: RewardConfig) -> np.ndarray:
    return x.touching


REWARD_KERNELS: dict[str, RewardKernel] = {
    "progress": _progress,
    "arrival": _arrival,
    "collision": _collision,
    "time": _time,
    "halt": _halt,
    "passing": _passing,
    "clearance": _clearance,
    "touching": _touching,
}
"""Term name -> unweighted per-robot values; the order is the order of ``reward_terms``."""

REWARD_TERMS = tuple(REWARD_KERNELS)
"""The reward terms' names, in order."""


class RewardTable:
    """The configured weights and the kernels of the terms that are on (weight not 0).

    Args:
        config: The reward weights and term parameters.
    """

    def __init__(self, config: RewardConfig) -> None:
        self.config = config
        self.weights = np.array([float(getattr(config, term)) for term in REWARD_TERMS])
        self._on = [
            (k, kernel) for k, kernel in enumerate(REWARD_KERNELS.values()) if self.weights[k]
        ]
        self._rows = np.zeros((len(REWARD_TERMS), 0))

    def unweighted(self, inputs: RewardInputs) -> np.ndarray:
        """``(K, N)`` unweighted terms; rows of terms weighted 0 stay zero (never computed).

        The table's own buffer, valid until the next call (the step weighs it straight away):
        the rows of the terms that are on are overwritten, the others are never written.
        """
        n = len(inputs.progress_m)
        if self._rows.shape[1] != n:
            self._rows = np.zeros((len(REWARD_TERMS), n))
        out = self._rows
        config = self.config
        for k, kernel in self._on:
            out[k] = kernel(inputs, config)
        return out
