"""An RLlib checkpoint as a decentralized :class:`~corca_env.policies.base.Policy` (``rllib:PATH``).

``PATH`` is the ``checkpoint/`` folder that ``corca train --trainer rllib`` writes. Each robot
gets its own :class:`RllibPolicy`; instances of one checkpoint share the loaded module through
a small cache keyed by path and modification time. The module acts on one robot's observation
at a time (``forward_inference``), with the layout saved beside the checkpoint to re-encode
observations of an env whose flat vector differs, as ``sb3:PATH`` does.
"""

from __future__ import annotations

import functools
import json
from pathlib import Path
from typing import Any

import numpy as np

from corca_env.data_types import RobotObservation
from corca_env.training.features import FlatFeatures
from corca_env.training.rllib import LAYOUT_FILE, MISSING_RLLIB, MODULE_ID


@functools.lru_cache(maxsize=8)
def _cached_module(path: str, mtime_ns: int) -> tuple[Any, dict[str, Any]]:
    del mtime_ns  # part of the cache key only
    try:
        from ray.rllib.core.rl_module.rl_module import RLModule
    except ImportError:
        raise ValueError(MISSING_RLLIB.replace("corca train --trainer rllib", "rllib:")) from None
    folder = Path(path)
    facts = json.loads((folder / LAYOUT_FILE).read_text(encoding="utf-8"))
    module_dir = folder / "learner_group" / "learner" / "rl_module" / facts.get("module", MODULE_ID)
    module = RLModule.from_checkpoint(module_dir)
    return module, facts


def load_module(path: str | Path) -> tuple[Any, dict[str, Any]]:
    """The shared RLModule of the checkpoint at ``path`` and its saved facts, loaded once."""
    folder = Path(path).expanduser().resolve()
    if not (folder / LAYOUT_FILE).is_file():
        raise ValueError(
            f"rllib policy: no checkpoint of corca train --trainer rllib at {str(path)!r} (no "
            f"{LAYOUT_FILE}); pass the run's checkpoint/ folder"
        )
    return _cached_module(str(folder), (folder / LAYOUT_FILE).stat().st_mtime_ns)


class RllibPolicy:
    """Acts for one robot with the shared module of an RLlib checkpoint.

    Args:
        path: A ``checkpoint/`` folder written by :mod:`corca_env.training.rllib`.
        deterministic: Act with the distribution's mode rather than sampling.
    """

    def __init__(self, path: str | Path, deterministic: bool = True) -> None:
        self.module, facts = load_module(path)
        self.deterministic = deterministic
        self._features = FlatFeatures(int(facts["input_size"]), facts["layout"], "rllib policy")
        self._dist = self.module.get_inference_action_dist_cls()

    def reset(self, seed: int | None = None) -> None:
        """Forget stacked frames; ``seed`` is unused (sampling draws from torch's generator)."""
        self._features.reset()

    def act(self, observation: RobotObservation) -> np.ndarray:
        """The module's action, in ``[-1, 1]^2``, for this robot's observation."""
        import torch

        features = torch.from_numpy(self._features(observation))[None, :]
        with torch.no_grad():
            out = self.module.forward_inference({"obs": features})
            dist = self._dist.from_logits(out["action_dist_inputs"])
            action = (dist.to_deterministic() if self.deterministic else dist).sample()
        return np.clip(np.asarray(action[0], dtype=np.float64).reshape(2), -1.0, 1.0)
