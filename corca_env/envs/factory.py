"""Building envs by registered scenario name or YAML path, with overrides merged onto its YAML."""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from pettingzoo.utils import parallel_to_aec
from pettingzoo.utils.env import AECEnv

from corca_env.config import ConfigError, EnvConfig, deep_merge, from_dict, load_yaml
from corca_env.envs.corca_env import CorcaParallelEnv
from corca_env.scenarios import scenario_file_config, scenario_names
from corca_env.scenarios.registry import is_scenario_path

ScenarioRef = str | os.PathLike[str]
"""A registered scenario name, or the path of a scenario YAML file (``.yaml`` / ``.yml``)."""


def _scenario_id(scenario: ScenarioRef) -> str:
    """The name shown in ``metadata["name"]``: the file's stem for a path."""
    return (
        Path(scenario).stem
        if isinstance(scenario, os.PathLike) or scenario.endswith((".yaml", ".yml"))
        else scenario
    )


def resolve_config(
    scenario: ScenarioRef = "antipodal",
    scenario_params: Mapping[str, Any] | None = None,
    **overrides: Any,
) -> EnvConfig:
    """The :class:`EnvConfig` of a registered scenario with overrides merged in.

    Args:
        scenario: Registered scenario name (see :func:`corca_env.scenarios.scenario_names`) or
            the path of a scenario YAML file of the same form (a user's own scenario).
        scenario_params: Values merged into the scenario builder's params (``{"num_robots": 16}``).
        **overrides: Top-level :class:`EnvConfig` fields; mappings merge into the scenario's
            values (``robot={"drive": "omni"}``).

    Raises:
        ConfigError: On an unknown scenario, key or value, naming its dotted path.
    """
    data = scenario_file_config(scenario)
    if scenario_params is not None and not isinstance(scenario_params, Mapping):
        raise ConfigError(
            f"scenario_params={scenario_params!r} is not allowed: expected a mapping of the "
            "scenario builder's params"
        )
    if scenario_params:
        data = deep_merge(data, {"scenario": {"params": dict(scenario_params)}})
    return from_dict(EnvConfig, deep_merge(data, overrides))


def parallel_env(
    scenario: ScenarioRef = "antipodal",
    render_mode: str | None = None,
    config: EnvConfig | None = None,
    scenario_params: Mapping[str, Any] | None = None,
    **overrides: Any,
) -> CorcaParallelEnv:
    """A PettingZoo parallel env of a registered scenario (or of an explicit ``config``).

    ``scenario`` is a registered name or a YAML path; see :func:`resolve_config` for
    ``scenario_params`` and ``overrides``.

    Raises:
        ConfigError: On a scenario that is neither, a ``config`` that is not an
            :class:`EnvConfig`, or a bad key or value.
    """
    if config is not None:
        if not isinstance(config, EnvConfig):
            raise ConfigError(
                f"config={config!r} is not allowed: expected an EnvConfig (build one with "
                "corca_env.resolve_config or config_from_file; a scenario name or YAML path "
                "goes in the first argument)"
            )
        if overrides or scenario_params:
            raise ValueError(f"pass either config or overrides, not both (got {sorted(overrides)})")
        return CorcaParallelEnv(config, render_mode=render_mode)
    resolved = resolve_config(scenario, scenario_params, **overrides)
    return CorcaParallelEnv(resolved, render_mode=render_mode, scenario_id=_scenario_id(scenario))


def env(
    scenario: ScenarioRef = "antipodal", render_mode: str | None = None, **overrides: Any
) -> AECEnv:
    """The AEC form of :func:`parallel_env` (through PettingZoo's ``parallel_to_aec``)."""
    return parallel_to_aec(parallel_env(scenario, render_mode=render_mode, **overrides))


def env_ids() -> list[str]:
    """Registered ids, ``corca/<scenario>-v0``."""
    return [f"corca/{name}-v0" for name in scenario_names()]


def make(env_id: ScenarioRef, render_mode: str | None = None, **overrides: Any) -> CorcaParallelEnv:
    """Build a parallel env from its registered id (``"corca/crossing-v0"``) or a YAML path."""
    if is_scenario_path(env_id):
        return parallel_env(env_id, render_mode=render_mode, **overrides)
    ids = env_ids()
    if env_id not in ids:
        raise ValueError(f"unknown env id {env_id!r}: expected one of {ids}")
    name = str(env_id)[len("corca/") : -len("-v0")]
    return parallel_env(name, render_mode=render_mode, **overrides)


def config_from_file(path: str | os.PathLike[str]) -> EnvConfig:
    """An :class:`EnvConfig` from a YAML file of full env settings (a scenario file, for one).

    Raises:
        ConfigError: On a missing file, invalid YAML, duplicate keys or a bad key or value.
    """
    if not Path(path).is_file():
        raise ConfigError(f"config file {str(path)!r} does not exist")
    return from_dict(EnvConfig, load_yaml(Path(path)))
