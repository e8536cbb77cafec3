"""C-ORCA: ORCA plus explicit, individually switchable traffic rules (left-hand traffic)."""

from corca_env.policies.corca.params import CorcaParams, RuleSwitches, RuleThresholds
from corca_env.policies.corca.policy import CorcaBatchPolicy, CorcaController, CorcaPolicy

__all__ = [
    "CorcaBatchPolicy",
    "CorcaController",
    "CorcaParams",
    "CorcaPolicy",
    "RuleSwitches",
    "RuleThresholds",
]
