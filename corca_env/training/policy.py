"""A saved SB3 model as a decentralized :class:`~corca_env.policies.base.Policy` (``sb3:PATH``).

Each robot gets its own :class:`Sb3Policy` instance, but instances of one file share the loaded
network through a small cache keyed by path and modification time (so a re-saved file reloads).
"""

from __future__ import annotations

import functools
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3 import PPO

from corca_env.atomic import publish
from corca_env.data_types import RobotObservation
from corca_env.training.features import FlatFeatures, encode_frame, layout

__all__ = ["LAYOUT_ATTRIBUTE", "Sb3Policy", "encode_frame", "layout", "load_model", "save_model"]

LAYOUT_ATTRIBUTE = "corca_observation_layout"
"""Model attribute, saved in the zip, holding the training observation layout (:func:`layout`)."""


def save_model(model: Any, path: str | Path) -> None:
    """Save an SB3 model atomically: a complete ``.zip`` at ``path`` or the old file untouched."""
    target = Path(path)
    handle, temp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.stem}.", suffix=".zip")
    os.close(handle)
    try:
        model.save(temp)
        publish(temp, target)
    except BaseException:
        Path(temp).unlink(missing_ok=True)
        raise


@functools.lru_cache(maxsize=8)
def _cached_model(path: str, mtime_ns: int) -> PPO:
    del mtime_ns  # part of the cache key only
    return PPO.load(path, device="cpu")


def load_model(path: str | Path) -> PPO:
    """The PPO model saved at ``path``, loaded once per file version and shared."""
    resolved = Path(path).expanduser().resolve()
    if not resolved.is_file():
        raise ValueError(f"sb3 policy: no model file at {str(path)!r}")
    return _cached_model(str(resolved), resolved.stat().st_mtime_ns)


class Sb3Policy:
    """Acts for one robot with a saved SB3 PPO model.

    The model sees ``observation.flat`` when its length is the model's input size. Otherwise (an
    env with another observation layout, e.g. an evaluation scenario without neighbours in its
    flat vector) the frame is re-encoded from the structured observation with the layout saved
    in the model at training time, stacking frames itself when the model was trained stacked.

    Args:
        path: A ``model.zip`` written by :mod:`corca_env.training` (or any PPO on the env's Box).
        deterministic: Use the distribution's mode rather than sampling.
    """

    def __init__(self, path: str | Path, deterministic: bool = True) -> None:
        self.model = load_model(path)
        self.deterministic = deterministic
        size = spaces.flatdim(self.model.observation_space)
        saved = getattr(self.model, LAYOUT_ATTRIBUTE, None)
        self._features = FlatFeatures(size, saved, "sb3 policy")

    def reset(self, seed: int | None = None) -> None:
        """Forget stacked frames; ``seed`` is unused (sampling draws from torch's generator)."""
        self._features.reset()

    def act(self, observation: RobotObservation) -> np.ndarray:
        """The model's action, in ``[-1, 1]^2``, for this robot's observation."""
        action, _ = self.model.predict(
            self._features(observation), deterministic=self.deterministic
        )
        return np.clip(np.asarray(action, dtype=np.float64).reshape(2), -1.0, 1.0)
