"""Building envs by registered scenario name, with keyword overrides merged onto its YAML."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from pettingzoo.utils import parallel_to_aec
from pettingzoo.utils.env import AECEnv

from corca_env.config import EnvConfig, deep_merge, from_dict, load_yaml
from corca_env.envs.corca_env import CorcaParallelEnv
from corca_env.scenarios import scenario_file_config, scenario_names


def resolve_config(
    scenario: str = "antipodal",
    scenario_params: Mapping[str, Any] | None = None,
    **overrides: Any,
) -> EnvConfig:
    """The :class:`EnvConfig` of a registered scenario with overrides merged in.

    Args:
        scenario: Registered scenario name (see :func:`corca_env.scenarios.scenario_names`).
        scenario_params: Values merged into the scenario builder's params (``{"num_robots": 16}``).
        **overrides: Top-level :class:`EnvConfig` fields; mappings merge into the scenario's
            values (``robot={"drive": "omni"}``).

    Raises:
        ConfigError: On an unknown scenario, key or value, naming its dotted path.
    """
    data = scenario_file_config(scenario)
    if scenario_params:
        data = deep_merge(data, {"scenario": {"params": dict(scenario_params)}})
    return from_dict(EnvConfig, deep_merge(data, overrides))


def parallel_env(
    scenario: str = "antipodal",
    render_mode: str | None = None,
    config: EnvConfig | None = None,
    scenario_params: Mapping[str, Any] | None = None,
    **overrides: Any,
) -> CorcaParallelEnv:
    """A PettingZoo parallel env of a registered scenario (or of an explicit ``config``).

    See :func:`resolve_config` for ``scenario_params`` and ``overrides``.
    """
    if config is not None:
        if overrides or scenario_params:
            raise ValueError(f"pass either config or overrides, not both (got {sorted(overrides)})")
        return CorcaParallelEnv(config, render_mode=render_mode)
    resolved = resolve_config(scenario, scenario_params, **overrides)
    return CorcaParallelEnv(resolved, render_mode=render_mode, scenario_id=scenario)


def env(scenario: str = "antipodal", render_mode: str | None = None, **overrides: Any) -> AECEnv:
    """The AEC form of :func:`parallel_env` (through PettingZoo's ``parallel_to_aec``)."""
    return parallel_to_aec(parallel_env(scenario, render_mode=render_mode, **overrides))


def env_ids() -> list[str]:
    """Registered ids, ``corca/<scenario>-v0``."""
    return [f"corca/{name}-v0" for name in scenario_names()]


def make(env_id: str, render_mode: str | None = None, **overrides: Any) -> CorcaParallelEnv:
    """Build a parallel env from its registered id, e.g. ``make("corca/crossing-v0")``."""
    ids = env_ids()
    if env_id not in ids:
        raise ValueError(f"unknown env id {env_id!r}: expected one of {ids}")
    return parallel_env(env_id[len("corca/") : -len("-v0")], render_mode=render_mode, **overrides)


def config_from_file(path: str) -> EnvConfig:
    """An :class:`EnvConfig` from a YAML file of full env settings."""
    return from_dict(EnvConfig, load_yaml(path))
