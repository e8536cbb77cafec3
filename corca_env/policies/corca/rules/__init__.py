"""The C-ORCA rules, one module per rule switch, and what they share (:mod:`.base`).

:mod:`.right_priority`, :mod:`.keep_left`, :mod:`.overtaking`, :mod:`.left_turn`,
:mod:`.recovery` (deadlock recovery), :mod:`.squeeze`, :mod:`.close_quarters` (the turn and
brake guards) and :mod:`.passage` (passage priority) each hold one rule of
:class:`~corca_env.policies.corca.params.RuleSwitches`;
:mod:`corca_env.policies.corca.kernel` composes them into the team step.
"""

from corca_env.policies.corca.rules.base import (
    BEHIND,
    CONFLICT,
    HEAD_ON,
    ON_RIGHT,
    RECIPROCAL_SHARE,
    SAME_DIRECTION,
    STANDING,
    RuleConstants,
    RuleFlags,
    RuleState,
    constants,
    flags,
    fresh_state,
    in_velocity_obstacle,
    relations,
    rotate,
    unit,
)

__all__ = [
    "BEHIND",
    "CONFLICT",
    "HEAD_ON",
    "ON_RIGHT",
    "RECIPROCAL_SHARE",
    "SAME_DIRECTION",
    "STANDING",
    "RuleConstants",
    "RuleFlags",
    "RuleState",
    "constants",
    "flags",
    "fresh_state",
    "in_velocity_obstacle",
    "relations",
    "rotate",
    "unit",
]
