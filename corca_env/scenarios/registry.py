"""Scenario registry: builder names to (params class, build function); YAML files to scenarios.

A *builder* makes a :class:`ScenarioSpec` from typed params. A registered *scenario* is a YAML
file under ``configs/scenarios/``: a builder name, its params and any env settings it implies
(``antipodal_jittered`` is the ``antipodal`` builder with a start jitter). Wherever a scenario
name is accepted, the path of such a YAML file (ending ``.yaml`` or ``.yml``) is accepted too.

Own builders: set ``scenario.name`` to ``"package.module:function"`` (importable from
``sys.path``) or ``"path/to/file.py:function"`` (a relative path is taken from the YAML file's
folder). The function is called as ``function(params, robot_radius_m, rng)`` and returns a
:class:`ScenarioSpec`; the annotation of its first parameter is a frozen dataclass of the params
(with a ``num_robots`` field), checked as strictly as the shipped builders' params. It is
resolved by import in every process that builds the scenario, so worker processes (``spawn``
or ``fork``, ``corca eval --workers``) find it with nothing registered by hand.
"""

from __future__ import annotations

import dataclasses
import importlib
import importlib.util
import inspect
import os
import sys
import typing
from collections.abc import Callable
from pathlib import Path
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
from corca_env.scenarios.layout import check_layout, check_robot_count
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


YAML_SUFFIXES = (".yaml", ".yml")
"""A scenario given with one of these endings is a file path, not a registered name."""


def is_scenario_path(scenario: object) -> bool:
    """True when ``scenario`` names a YAML file (a ``PathLike`` or a string ending ``.yaml``)."""
    if isinstance(scenario, os.PathLike):
        return True
    return isinstance(scenario, str) and scenario.lower().endswith(YAML_SUFFIXES)


def scenario_names() -> list[str]:
    """Names of the registered scenarios (the YAML files under ``configs/scenarios``)."""
    return sorted(p.stem for p in (configs_dir() / "scenarios").glob("*.yaml"))


def scenario_file_config(name: str | os.PathLike[str]) -> dict[str, Any]:
    """The env settings of a registered scenario's YAML file, or of the YAML file at a path.

    Raises:
        ConfigError: If no scenario of that name is registered (with a "did you mean" hint), the
            file does not exist, or it is not a valid config file.
    """
    if is_scenario_path(name):
        path = Path(name).expanduser()
        if not path.is_file():
            raise ConfigError(f"scenario={str(name)!r}: no such file (expected a scenario YAML)")
        return _absolute_builder_file(load_yaml(path), path.resolve().parent)
    names = scenario_names()
    if not isinstance(name, str):
        raise ConfigError(
            f"scenario={name!r} is not allowed: expected a registered scenario name (one of: "
            f"{', '.join(names)}) or the path of a scenario YAML file"
        )
    if name not in names:
        raise unknown_choice_error("scenario", name, names)
    return load_yaml(configs_dir() / "scenarios" / f"{name}.yaml")


def _absolute_builder_file(data: dict[str, Any], folder: Path) -> dict[str, Any]:
    """Anchor a relative ``file.py:function`` builder to the folder of the YAML naming it."""
    scenario = data.get("scenario")
    if not isinstance(scenario, dict):
        return data
    name = scenario.get("name")
    if isinstance(name, str) and ":" in name:
        module, _, attr = name.rpartition(":")
        if module.endswith(".py") and not Path(module).is_absolute():
            return {**data, "scenario": {**scenario, "name": f"{folder / module}:{attr}"}}
    return data


def _import_builder(name: str) -> tuple[type, Builder]:
    """The (params class, build function) of a ``module:function`` or ``file.py:function``."""
    module_name, _, attr = name.rpartition(":")
    where = f"scenario.name={name!r}"
    try:
        if module_name.endswith(".py"):
            path = Path(module_name)
            key = f"corca_user_builder_{abs(hash(str(path.resolve())))}"
            module = sys.modules.get(key)
            if module is None:
                spec = importlib.util.spec_from_file_location(key, path)
                if spec is None or spec.loader is None or not path.is_file():
                    raise ConfigError(f"{where}: no such builder file {str(path)!r}")
                module = importlib.util.module_from_spec(spec)
                sys.modules[key] = module
                try:
                    spec.loader.exec_module(module)
                except BaseException:
                    del sys.modules[key]
                    raise
        else:
            module = importlib.import_module(module_name)
    except ConfigError:
        raise
    except Exception as err:
        raise ConfigError(
            f"{where}: cannot import {module_name!r} ({type(err).__name__}: {err}); expected "
            "'package.module:function' importable from sys.path or 'path/to/file.py:function'"
        ) from None
    build = getattr(module, attr, None)
    if not callable(build):
        raise ConfigError(f"{where}: {module_name!r} has no function {attr!r}")
    params = list(inspect.signature(build).parameters)
    try:
        params_cls = typing.get_type_hints(build).get(params[0]) if params else None
    except Exception:
        params_cls = None
    if not (isinstance(params_cls, type) and dataclasses.is_dataclass(params_cls)):
        raise ConfigError(
            f"{where}: the first parameter of {attr}() must be annotated with the params "
            "dataclass (build(params: MyParams, robot_radius_m: float, rng) -> ScenarioSpec)"
        )
    if "num_robots" not in {f.name for f in dataclasses.fields(params_cls)}:
        raise ConfigError(f"{where}: {params_cls.__name__} needs a num_robots field")
    return params_cls, build


def builder(name: str) -> tuple[type, Builder]:
    """The (params class, build function) of a registered builder name or an import path.

    Raises:
        ConfigError: On an unknown name or an import path that does not give a builder.
    """
    if not isinstance(name, str):
        raise ConfigError(f"scenario.name={name!r} is not allowed: expected a string")
    if name in BUILDERS:
        return BUILDERS[name]
    if ":" in name:
        return _import_builder(name)
    raise unknown_choice_error("scenario.name", name, list(BUILDERS))


def scenario_params(config: ScenarioConfig) -> Any:
    """Validate a scenario's params against its builder's params class."""
    params_cls, _ = builder(config.name)
    params: Any = from_dict(params_cls, config.params, "scenario.params.")
    check_robot_count(params.num_robots)
    return params


def build_scenario(
    config: ScenarioConfig, robot_radius_m: float, rng: np.random.Generator
) -> ScenarioSpec:
    """Build and validate the spec of one episode from a seeded generator."""
    params: Any = scenario_params(config)
    _, build = builder(config.name)
    check_layout(config.name, params, robot_radius_m, build)
    try:
        spec = build(params, robot_radius_m, rng)
    except ConfigError as err:
        if str(err).startswith("scenario.params."):
            raise  # a rule of the parameters, the same for every seed
        raise ConfigError(f"{err} [{_seed_of(rng)}]") from None
    if spec.num_robots != params.num_robots:
        raise ConfigError(
            f"scenario '{config.name}' built {spec.num_robots} robots, not {params.num_robots}"
        )
    try:
        spec.validate(robot_radius_m)
    except ConfigError as err:
        if str(err).startswith("scenario.params."):
            raise
        raise ConfigError(f"{err} [{_seed_of(rng)}]") from None
    return spec


def _seed_of(rng: np.random.Generator) -> str:
    """Where a generator comes from, for errors: the ``reset(seed)`` and the stream."""
    seed_seq = getattr(rng.bit_generator, "seed_seq", None)
    entropy = getattr(seed_seq, "entropy", None)
    key = tuple(getattr(seed_seq, "spawn_key", ()))
    return f"drawn with seed={entropy}" + (f", stream {key}" if key else "")
