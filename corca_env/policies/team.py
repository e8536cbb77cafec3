"""A team of decentralized controllers, one per robot, driven from one observation batch.

Evaluation, rendering and training all act through a :class:`Team`. A policy with a compiled
batched form (ORCA) computes every row in one call, each row from that row alone; any other
policy is wrapped by :class:`PerRobotTeam`, one instance per agent acting on its own
:class:`~corca_env.data_types.RobotObservation`. Either way no robot sees another's state.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping
from typing import Any, Protocol

import numpy as np

from corca_env.data_types import ObservationBatch
from corca_env.policies.base import Policy
from corca_env.policies.registry import make_policy


def policy_seeds(seed: int | None, count: int) -> list[int | None]:
    """Independent per-robot policy seeds derived from an episode seed (``None`` stays None)."""
    if seed is None:
        return [None] * count
    return [int(child.generate_state(1)[0]) for child in np.random.SeedSequence(seed).spawn(count)]


class Team(Protocol):
    """Acts for several robots at once, each from its own row of the batch."""

    def reset(self, seeds: Mapping[str, int | None]) -> None:
        """Start an episode for these agents, each with its own seed."""
        ...

    def act_batch(self, batch: ObservationBatch) -> np.ndarray:
        """Normalized actions ``(n, 2)``, row ``i`` for ``batch.agents[i]``."""
        ...


class PerRobotTeam:
    """One :class:`Policy` instance per agent, each acting on its own observation.

    Args:
        factory: Makes a fresh policy instance.
    """

    def __init__(self, factory: Callable[[], Policy]) -> None:
        self._factory = factory
        self.policies: dict[str, Policy] = {}

    def reset(self, seeds: Mapping[str, int | None]) -> None:
        """A fresh, seeded instance per agent."""
        self.policies = {agent: self._factory() for agent in seeds}
        for agent, seed in seeds.items():
            self.policies[agent].reset(seed=seed)

    def act_batch(self, batch: ObservationBatch) -> np.ndarray:
        """Each agent's policy acts on its own row."""
        actions = [self.policies[a].act(batch.row(i)) for i, a in enumerate(batch.agents)]
        return np.asarray(actions, dtype=np.float64).reshape(len(batch.agents), 2)


def _orca_team(**params: Any) -> Team:
    from corca_env.policies.orca import OrcaBatchPolicy, OrcaParams

    return OrcaBatchPolicy(OrcaParams.from_dict(params))


def _corca_team(**params: Any) -> Team:
    from corca_env.policies.corca import CorcaBatchPolicy, CorcaParams

    return CorcaBatchPolicy(CorcaParams.from_dict(params))


_BATCHED: dict[str, Callable[..., Team]] = {"orca": _orca_team, "corca": _corca_team}
"""Policies with a compiled batched form (identical results to their per-robot form)."""


def make_team(name: str, batched: bool = True, **params: Any) -> Team:
    """The team controller of a registered policy.

    Args:
        name: A name accepted by :func:`~corca_env.policies.registry.make_policy`.
        batched: Use the compiled batched form where one exists.
        **params: The policy's parameters.
    """
    if batched and name in _BATCHED:
        return _BATCHED[name](**params)
    make_policy(name, **params)  # fail early on a bad name or parameter
    return PerRobotTeam(functools.partial(make_policy, name, **params))  # picklable
