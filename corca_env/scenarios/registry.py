"""Scenario registry: builder names to (params class, build function); YAML files to scenarios.

A *builder* makes a :class:`ScenarioSpec` from typed params. A registered *scenario* is a YAML
file under ``configs/scenarios/``: a builder name, its params and any env settings it implies
(``antipodal_jittered`` is the ``antipodal`` builder with a start jitter).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from corca_env.config import (
    ConfigError,
    ScenarioConfig,
    configs_dir,
    from_dict,
    load_yaml,
    unknown_choice_error,
)
from corca_env.scenarios import antipodal, arena, corridors, rooms
from corca_env.scenarios.spec import ScenarioSpec

Builder = Callable[[Any, float, np.random.Generator], ScenarioSpec]

BUILDERS: dict[str, tuple[type, Builder]] = {
    "antipodal": (antipodal.AntipodalParams, antipodal.build),
    "corridor_headon": (corridors.CorridorHeadonParams, corridors.build_headon),
    "overtaking": (corridors.OvertakingParams, corridors.build_overtaking),
    "crossing": (rooms.CrossingParams, rooms.build_crossing),
    "doorway": (rooms.DoorwayParams, rooms.build_doorway),
    "random_arena": (arena.RandomArenaParams, arena.build_random_arena),
    "roaming": (arena.RoamingParams, arena.build_roaming),
}


def scenario_names() -> list[str]:
    """Names of the registered scenarios (the YAML files under ``configs/scenarios``)."""
    return sorted(p.stem for p in (configs_dir() / "scenarios").glob("*.yaml"))


def scenario_file_config(name: str) -> dict[str, Any]:
    """The env settings a registered scenario's YAML file holds.

    Raises:
        ConfigError: If no scenario of that name is registered (with a "did you mean" hint).
    """
    names = scenario_names()
    if name not in names:
        raise unknown_choice_error("scenario", name, names)
    return load_yaml(configs_dir() / "scenarios" / f"{name}.yaml")


def scenario_params(config: ScenarioConfig) -> Any:
    """Validate a scenario's params against its builder's params class."""
    if config.name not in BUILDERS:
        raise unknown_choice_error("scenario.name", config.name, list(BUILDERS))
    params_cls, _ = BUILDERS[config.name]
    return from_dict(params_cls, config.params, "scenario.params.")


def build_scenario(
    config: ScenarioConfig, robot_radius_m: float, rng: np.random.Generator
) -> ScenarioSpec:
    """Build and validate the spec of one episode from a seeded generator."""
    params = scenario_params(config)
    _, build = BUILDERS[config.name]
    spec = build(params, robot_radius_m, rng)
    if spec.num_robots != params.num_robots:
        raise ConfigError(
            f"scenario '{config.name}' built {spec.num_robots} robots, not {params.num_robots}"
        )
    spec.validate(robot_radius_m)
    return spec
