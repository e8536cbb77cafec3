"""The Gymnasium space of the flat observation (layout, encoder: :mod:`corca_env.sim.encoding`)."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from corca_env.config import EnvConfig
from corca_env.sim.encoding import bounds


def observation_space(config: EnvConfig) -> spaces.Box:
    """The flat ``float32`` Box of one agent's observation."""
    low, high = bounds(config)
    return spaces.Box(low=low, high=high, dtype=np.float32)
