"""C-ORCA: ORCA plus explicit, individually switchable traffic rules (left-hand traffic)."""

from corca_env.policies.corca.params import CorcaParams, RuleSwitches, RuleThresholds
from corca_env.policies.corca.policy import CorcaPolicy

__all__ = ["CorcaParams", "CorcaPolicy", "RuleSwitches", "RuleThresholds"]
