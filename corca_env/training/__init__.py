"""Training with parameters shared by all robots: SB3 PPO (``train`` extra) or RLlib (``rllib``).

Only this package imports SB3, RLlib and torch. ``main`` loads them on call, so that subprocess
env workers (:mod:`corca_env.training.copies`) start without torch.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from corca_env.config import ConfigError

TRAINERS = ("sb3", "rllib")
"""``corca train --trainer``: SB3 (default, :mod:`.train`) or RLlib (:mod:`.rllib`)."""


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``corca train`` with ``argv`` (``--trainer`` picks :mod:`.train` or :mod:`.rllib`)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    picker = argparse.ArgumentParser(prog="corca train", add_help=False)
    picker.add_argument("--trainer", choices=TRAINERS, default="sb3")
    trainer = picker.parse_known_args(argv)[0].trainer
    if trainer == "rllib":
        from corca_env.training.rllib import main as rllib_main

        return rllib_main(argv)
    try:
        from corca_env.training.train import main as train_main
    except ImportError as err:
        raise ConfigError(
            f"corca train needs the train extra ({err}); install PyTorch, then "
            "pip install 'corca-env[train]' (or pass --trainer rllib with the rllib extra)"
        ) from None
    return train_main(argv)


__all__ = ["main"]
