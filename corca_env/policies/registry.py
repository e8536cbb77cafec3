"""Policies by name: ``make_policy("orca", time_horizon=5.0)``.

A plain name maps to a factory taking keyword parameters; a ``prefix:ARG`` name (for example a
learned model's path) maps to a factory taking ``ARG`` first. Adding a policy to the package is
one line in :data:`_FACTORIES` or :data:`_PREFIX_FACTORIES`; factories import lazily so that
optional dependencies load only when used. A user's own policy needs no change here: the name
``package.module:Factory`` imports ``Factory`` (a class or function returning a policy) in each
process that asks for it, worker processes included.
"""

from __future__ import annotations

import difflib
import importlib
from collections.abc import Callable
from typing import Any

from corca_env.policies.base import Policy


def _orca(**params: Any) -> Policy:
    from corca_env.policies.orca import OrcaParams, OrcaPolicy

    return OrcaPolicy(OrcaParams.from_dict(params))


def _corca(**params: Any) -> Policy:
    from corca_env.policies.corca import CorcaParams, CorcaPolicy

    return CorcaPolicy(CorcaParams.from_dict(params))


def _goal_seek(**params: Any) -> Policy:
    from corca_env.policies.goal_seek import GoalSeekPolicy

    return GoalSeekPolicy(**params)


def _random(**params: Any) -> Policy:
    from corca_env.policies.random_policy import RandomPolicy

    return RandomPolicy(**params)


def _sb3(path: str, **params: Any) -> Policy:
    from corca_env.training.policy import Sb3Policy

    return Sb3Policy(path, **params)


def _rllib(path: str, **params: Any) -> Policy:
    from corca_env.training.rllib_policy import RllibPolicy

    return RllibPolicy(path, **params)


_FACTORIES: dict[str, Callable[..., Policy]] = {
    "orca": _orca,
    "corca": _corca,
    "goal_seek": _goal_seek,
    "random": _random,
}

_PREFIX_FACTORIES: dict[str, Callable[..., Policy]] = {"sb3": _sb3, "rllib": _rllib}
"""``prefix -> factory(arg, **params)`` for names written ``prefix:arg``."""

POLICY_NAMES: tuple[str, ...] = (*_FACTORIES, *(f"{p}:PATH" for p in _PREFIX_FACTORIES))
"""The accepted names (prefixed ones shown with a placeholder argument)."""


def make_policy(name: str, **params: Any) -> Policy:
    """Build a new policy instance by registered name.

    Args:
        name: One of :data:`POLICY_NAMES` (``prefix:ARG`` for prefixed factories).
        **params: Passed to the policy's factory (for ``orca``: :class:`OrcaParams` fields).

    Raises:
        ValueError: On an unknown name, with the allowed names and a "did you mean" hint.
    """
    if name in _FACTORIES:
        return _FACTORIES[name](**params)
    prefix, sep, arg = name.partition(":")
    if sep and prefix in _PREFIX_FACTORIES:
        return _PREFIX_FACTORIES[prefix](arg, **params)
    if sep and arg.isidentifier():
        return _imported(prefix, arg)(**params)
    close = difflib.get_close_matches(name, POLICY_NAMES, n=1)
    hint = f"; did you mean '{close[0]}'?" if close else ""
    raise ValueError(
        f"unknown policy {name!r}{hint} (allowed: {', '.join(POLICY_NAMES)}, or "
        "'package.module:Factory' for a policy of your own)"
    )


def _imported(module: str, attribute: str) -> Callable[..., Policy]:
    """The factory ``module:attribute`` of a user's policy, imported by module path."""
    try:
        factory = getattr(importlib.import_module(module), attribute)
    except (ImportError, AttributeError) as err:
        raise ValueError(
            f"policy '{module}:{attribute}' could not be imported ({err}): expected an "
            "importable module and a class or function in it"
        ) from None
    if not callable(factory):
        raise ValueError(f"policy '{module}:{attribute}' is not callable")
    return factory
