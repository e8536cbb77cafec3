"""Validation of the agents' actions: every mistake named with the agent, the value and the rule."""

from __future__ import annotations

from collections.abc import Collection, Sequence
from typing import Any, NoReturn

import numpy as np


def action_rows(
    actions: Any, agents: Sequence[str], live: Collection[str], known: Collection[str]
) -> np.ndarray:
    """The actions of a PettingZoo action dict as ``(len(actions), 2)`` rows, in dict order.

    Args:
        actions: Agent name -> action.
        agents: The live agents, in order.
        live: The same names as a set (for fast membership).
        known: Every agent name of the env.

    Raises:
        ValueError: Not a dict, a key that is not a live agent, a live agent without an action,
            or an action that is not a finite pair.
    """
    if not isinstance(actions, dict):
        raise ValueError(f"actions must be a dict agent -> action, got {type(actions).__name__}")
    if len(actions) != len(agents) or not all(a in live for a in actions):
        _explain_bad_keys(actions, agents, live, known)
    try:
        values = np.array(list(actions.values()), dtype=float)
    except (ValueError, TypeError):
        values = np.empty(0)
    if values.shape != (len(actions), 2) or not np.isfinite(values).all():
        _explain_bad_values(actions, agents)
    return values


def action_array(actions: Any, agents: Sequence[str]) -> np.ndarray:
    """An ``(len(agents), 2)`` action array as ``float64``, row ``i`` for ``agents[i]``.

    Raises:
        ValueError: A wrong shape or a non-finite action (naming the agent).
    """
    values = np.asarray(actions, dtype=np.float64)
    if values.shape != (len(agents), 2) or not np.isfinite(values).all():
        _explain_bad_values(dict(zip(agents, values, strict=False)), agents, values.shape)
    return values


def _explain_bad_keys(
    actions: dict[str, Any], agents: Sequence[str], live: Collection[str], known: Collection[str]
) -> NoReturn:
    for agent in actions:
        if agent not in live:
            state = "unknown" if agent not in known else "not live"
            raise ValueError(f"action for {state} agent {agent!r}: live agents are {list(agents)}")
    missing = sorted(set(live).difference(actions))
    raise ValueError(f"no action for live agents {missing}")


def _explain_bad_values(
    actions: dict[str, Any], agents: Sequence[str], shape: tuple[int, ...] | None = None
) -> NoReturn:
    if shape is not None and shape[:1] != (len(agents),):
        raise ValueError(
            f"actions have shape {shape}: expected ({len(agents)}, 2), one row per live "
            f"agent {list(agents)}"
        )
    for agent, action in actions.items():
        value = np.asarray(action, dtype=float)
        if value.shape != (2,):
            raise ValueError(f"action of {agent} has shape {value.shape}: expected (2,) in [-1, 1]")
        if not np.all(np.isfinite(value)):
            raise ValueError(f"action of {agent} is not finite: {value.tolist()}")
    raise ValueError(f"actions must be finite pairs, one per live agent {list(agents)}")
