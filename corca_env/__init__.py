"""corca_env: Pioneer 3-AT robots, sonar, ORCA and C-ORCA in a PettingZoo parallel environment.

Quick start::

    import corca_env
    env = corca_env.parallel_env("crossing")
    observations, infos = env.reset(seed=0)

    single = corca_env.gym_env("crossing", others="orca")  # Gymnasium: corca/crossing-single-v0
"""

from corca_env.kernel_cache import configure as _configure_kernel_cache

_configure_kernel_cache()  # before any kernel is defined (corca_env.kernel_cache says why)

from corca_env.config import ConfigError, EnvConfig  # noqa: E402
from corca_env.envs import (  # noqa: E402
    CorcaParallelEnv,
    config_from_file,
    env,
    env_ids,
    make,
    parallel_env,
    resolve_config,
)
from corca_env.envs.single_agent import gym_env, register_envs  # noqa: E402
from corca_env.scenarios import scenario_names  # noqa: E402

register_envs(scenario_names())

__version__ = "0.1.0"

__all__ = [
    "ConfigError",
    "CorcaParallelEnv",
    "EnvConfig",
    "config_from_file",
    "env",
    "env_ids",
    "gym_env",
    "make",
    "parallel_env",
    "resolve_config",
]
