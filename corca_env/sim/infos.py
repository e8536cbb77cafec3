"""Per-robot info dicts of a step, built once for the PettingZoo adapter and the training runner."""

from __future__ import annotations

from typing import Any

from corca_env.sim.episode import StepArrays
from corca_env.sim.rewards import REWARD_TERMS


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
            "reward_terms": dict(zip(REWARD_TERMS, terms, strict=True)),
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
