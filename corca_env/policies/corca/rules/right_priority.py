"""Right priority: give way (take the larger share) to a conflicting crossing robot on the right."""

from __future__ import annotations

import numpy as np
from numba import njit

from corca_env.policies.corca.rules.base import CONFLICT, ON_RIGHT, RuleConstants


@njit(cache=True)
def give_way(shares: np.ndarray, rel: np.ndarray, c: RuleConstants) -> None:
    """Set ``yield_share`` in ``shares`` ``(k,)`` for each conflicting robot on the right.

    Only inside a conflict and never below ORCA's 0.5, so a pair's shares still sum to at least
    1 and safety never rests on the other robot alone (docs/decisions.md).
    """
    for j in range(rel.shape[0]):
        if rel[j, CONFLICT] and rel[j, ON_RIGHT]:
            shares[j] = c.yield_share
