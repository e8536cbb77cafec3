"""Per-robot info dicts of a step, built once for the PettingZoo adapter and the training runner."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from corca_env.sim.episode import StepArrays
from corca_env.sim.rewards import REWARD_TERMS


def _dict_builder(keys: Sequence[str]) -> Callable[[Sequence[Any]], dict[str, Any]]:
    """A function ``values -> {keys[k]: values[k]}`` written as one dict display.

    Eight robots a step each get a dict of the reward terms; a display is about twice as fast
    as ``dict(zip(keys, values))``. Generated with ``eval`` as ``dataclasses`` generates its
    methods: the keys are this module's own term names, checked to be identifiers.
    """
    if not all(key.isidentifier() for key in keys):
        raise ValueError(f"reward term names must be identifiers: {list(keys)}")
    display = ", ".join(f"{key!r}: values[{k}]" for k, key in enumerate(keys))
    builder: Callable[[Sequence[Any]], dict[str, Any]] = eval(f"lambda values: {{{display}}}")
    return builder


_reward_terms = _dict_builder(REWARD_TERMS)


def step_infos(step: StepArrays) -> list[dict[str, Any]]:
    """One info dict per robot (``{}`` for robots that did not act this step).

    Keys: ``reward_terms`` (term name -> weighted value), ``halted``, ``in_deadlock``,
    ``in_group_stall``, ``collided``, ``at_goal`` and ``goals_reached``.
    """
    rows = zip(
        step.acted.tolist(), step.reward_terms.tolist(), step.halted.tolist(),
        step.in_deadlock.tolist(), step.in_group_stall.tolist(), step.collided.tolist(),
        step.at_goal.tolist(), step.goals_reached.tolist(), strict=True,
    )  # fmt: skip
    return [
        {
            "reward_terms": _reward_terms(terms),
            "halted": halted,
            "in_deadlock": in_deadlock,
            "in_group_stall": in_group_stall,
            "collided": collided,
            "at_goal": at_goal,
            "goals_reached": reached,
        }
        if acted
        else {}
        for acted, terms, halted, in_deadlock, in_group_stall, collided, at_goal, reached in rows
    ]
