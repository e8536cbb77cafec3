"""Uniformly random actions: a baseline and a smoke-test driver."""

from __future__ import annotations

import numpy as np

from corca_env.data_types import RobotObservation


class RandomPolicy:
    """Draws each action uniformly from ``[-1, 1]^2`` with a generator seeded in ``reset``."""

    def __init__(self) -> None:
        self._rng = np.random.default_rng(0)  # deterministic until reset(seed) reseeds it

    def reset(self, seed: int | None = None) -> None:
        """Reseed the generator (``None`` draws fresh entropy)."""
        self._rng = np.random.default_rng(seed)

    def act(self, observation: RobotObservation) -> np.ndarray:
        """A uniform random action, shape ``(2,)``; the observation is ignored."""
        return self._rng.uniform(-1.0, 1.0, size=2)
