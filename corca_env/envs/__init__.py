"""The PettingZoo adapter: env class, observation encoding, rendering, factories."""

from corca_env.envs.corca_env import CorcaParallelEnv
from corca_env.envs.factory import env, env_ids, make, parallel_env, resolve_config

__all__ = ["CorcaParallelEnv", "env", "env_ids", "make", "parallel_env", "resolve_config"]
