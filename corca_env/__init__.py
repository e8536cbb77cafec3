"""corca_env: Pioneer 3-AT robots, sonar, ORCA and C-ORCA in a PettingZoo parallel environment.

Quick start::

    import corca_env
    env = corca_env.parallel_env("crossing")
    observations, infos = env.reset(seed=0)
"""

from corca_env.config import ConfigError, EnvConfig
from corca_env.envs import CorcaParallelEnv, env, env_ids, make, parallel_env, resolve_config

__version__ = "0.1.0"

__all__ = [
    "ConfigError",
    "CorcaParallelEnv",
    "EnvConfig",
    "env",
    "env_ids",
    "make",
    "parallel_env",
    "resolve_config",
]
