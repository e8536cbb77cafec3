"""Strict validation of the actions handed to the env: shapes, types and finiteness, by agent.

Each action is a pair of finite real numbers (``(v, w)`` or ``(vx, vy)``, normally in
``[-1, 1]``; finite values outside are clipped by the drive model). Strings, bytes, booleans,
complex numbers and objects that merely convert to numbers are refused: ``"0.5"`` or ``True``
as a speed command is a bug in the caller, and numpy would accept it silently. Errors are
``ValueError`` naming the agent, the value and what is allowed.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from typing import Any

import numba
import numpy as np

ALLOWED = "a pair (shape (2,)) of finite real numbers, e.g. [0.5, -0.2] (no strings, bytes, bools)"
"""What an action may be, as the error messages say it."""

_REAL_KINDS = "fiu"
"""numpy dtype kinds of real numbers (float, signed and unsigned integer; not bool or complex)."""


def _is_real_scalar(value: object) -> bool:
    """True for Python and numpy ints and floats; False for bools, strings, bytes, complex."""
    if isinstance(value, bool | np.bool_ | str | bytes):
        return False
    return isinstance(value, numbers.Real) and not isinstance(value, np.ndarray)


@numba.njit(cache=True)
def _all_finite(values: np.ndarray) -> bool:
    """Whether every entry of a float array is finite.

    One compiled call: ``np.isfinite(a).all()`` is two, and the method reduction alone costs
    several times what the rest of a step's validation does.
    """
    for value in values.flat:  # noqa: SIM110 (a generator does not compile)
        if not math.isfinite(value):
            return False
    return True


def _short(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 120 else text[:117] + "..."


def validate_action(agent: str, action: Any) -> np.ndarray:
    """One agent's action as a float64 ``(2,)`` array.

    Raises:
        ValueError: Naming the agent, the value and what is allowed.
    """
    if isinstance(action, np.ndarray):
        if action.dtype.kind not in _REAL_KINDS:
            raise ValueError(
                f"action of {agent}={_short(action)} has dtype {action.dtype}: expected {ALLOWED}"
            )
        values = action.astype(np.float64)
    elif isinstance(action, list | tuple):
        bad = [v for v in action if not _is_real_scalar(v)]
        if bad:
            raise ValueError(
                f"action of {agent}={_short(action)} holds {_short(bad[0])} "
                f"({type(bad[0]).__name__}): expected {ALLOWED}"
            )
        values = np.array([float(v) for v in action], dtype=np.float64)
    else:
        raise ValueError(
            f"action of {agent}={_short(action)} ({type(action).__name__}): expected {ALLOWED}"
        )
    if values.shape != (2,):
        raise ValueError(
            f"action of {agent}={_short(action)} has shape {values.shape}: expected {ALLOWED}"
        )
    if not np.isfinite(values).all():
        raise ValueError(f"action of {agent}={_short(action)} is not finite: expected {ALLOWED}")
    return values


def validate_action_dict(actions: Any, live_agents: Sequence[str]) -> np.ndarray:
    """The live agents' actions of a PettingZoo ``step`` dict, ``(len(live_agents), 2)`` float64.

    Row ``k`` is ``live_agents[k]``'s action. Every live agent must have exactly one action and
    no other key may appear.

    Raises:
        ValueError: On a non-mapping, an unknown or not-live agent, a missing agent or a bad
            action (naming the agent, the value and what is allowed).
    """
    if type(actions) is dict and len(actions) == len(live_agents):
        try:  # the common case: one action array per live agent (so no other key), all finite
            rows = [actions[agent] for agent in live_agents]
        except KeyError:
            rows = []
        if rows and all(
            type(r) is np.ndarray and r.dtype.kind == "f" and r.shape == (2,) for r in rows
        ):
            fast = np.array(rows, dtype=np.float64)
            if _all_finite(fast):
                return fast
    if not isinstance(actions, Mapping):
        raise ValueError(
            f"actions={_short(actions)} ({type(actions).__name__}): expected a dict "
            f"agent -> action for the live agents {list(live_agents)}"
        )
    live = set(live_agents)
    for agent in actions:
        if agent not in live:
            raise ValueError(
                f"action for agent {_short(agent)}, which is not live: live agents are "
                f"{list(live_agents)}"
            )
    missing = [a for a in live_agents if a not in actions]
    if missing:
        raise ValueError(f"no action for live agents {missing}: every live agent must act")
    out = np.empty((len(live_agents), 2), dtype=np.float64)
    for k, agent in enumerate(live_agents):
        out[k] = validate_action(agent, actions[agent])
    return out


def validate_action_array(actions: Any, live_agents: Sequence[str]) -> np.ndarray:
    """An ``(n, 2)`` action array (row ``k`` for ``live_agents[k]``) as float64.

    Raises:
        ValueError: On a wrong type or shape, or a bad row (naming its agent).
    """
    n = len(live_agents)
    if isinstance(actions, np.ndarray):
        if actions.dtype.kind in _REAL_KINDS:
            if actions.shape != (n, 2):
                raise ValueError(
                    f"actions have shape {actions.shape}: expected ({n}, 2), one row per live "
                    f"agent {list(live_agents)}, each {ALLOWED}"
                )
            values = actions.astype(np.float64)
            if not _all_finite(values):
                k = int(np.flatnonzero(~np.isfinite(values).all(axis=1))[0])
                raise ValueError(
                    f"action of {live_agents[k]}={values[k].tolist()} is not finite: "
                    f"expected {ALLOWED}"
                )
            return values
        rows: Sequence[Any] = list(actions) if actions.ndim else []
    elif isinstance(actions, list | tuple):
        rows = actions
    else:
        raise ValueError(
            f"actions={_short(actions)} ({type(actions).__name__}): expected an ({n}, 2) array, "
            f"one row per live agent {list(live_agents)}"
        )
    if len(rows) != n:
        raise ValueError(
            f"actions have {len(rows)} rows: expected {n}, one per live agent {list(live_agents)}"
        )
    out = np.empty((n, 2), dtype=np.float64)
    for k, agent in enumerate(live_agents):
        out[k] = validate_action(agent, rows[k])
    return out
