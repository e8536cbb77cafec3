"""ORCA (van den Berg et al., ISRR 2011) as RVO2 implements it: lines, linear programs, policy."""

from corca_env.policies.orca.lines import ObstacleSet
from corca_env.policies.orca.params import OrcaParams
from corca_env.policies.orca.policy import OrcaBatchPolicy, OrcaPolicy
from corca_env.policies.orca.velocity import compute_new_velocities, compute_velocity

__all__ = [
    "ObstacleSet",
    "OrcaBatchPolicy",
    "OrcaParams",
    "OrcaPolicy",
    "compute_new_velocities",
    "compute_velocity",
]
