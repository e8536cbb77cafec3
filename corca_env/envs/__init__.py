"""The PettingZoo adapter: env class, observation encoding, rendering, factories."""

from corca_env.envs.corca_env import CorcaParallelEnv
from corca_env.envs.factory import (
    config_from_file,
    env,
    env_ids,
    make,
    parallel_env,
    resolve_config,
)

__all__ = [
    "CorcaParallelEnv",
    "config_from_file",
    "env",
    "env_ids",
    "make",
    "parallel_env",
    "resolve_config",
]
