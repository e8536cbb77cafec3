"""Training with SB3 PPO and parameters shared by all robots (the ``train`` extra).

Only this package imports SB3 and torch. ``main`` loads them on call, so that subprocess env
workers (:mod:`corca_env.training.copies`) start without torch.
"""

from __future__ import annotations

from collections.abc import Sequence


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``corca train`` with ``argv`` (see :mod:`corca_env.training.train`)."""
    from corca_env.training.train import main as train_main

    return train_main(argv)


__all__ = ["main"]
