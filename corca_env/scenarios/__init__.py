"""Scenarios: pure-data layouts, starts and goal schedules, built from seeded generators."""

from corca_env.scenarios.registry import (
    BUILDERS,
    build_scenario,
    scenario_file_config,
    scenario_names,
)
from corca_env.scenarios.spec import ScenarioSpec

__all__ = ["BUILDERS", "ScenarioSpec", "build_scenario", "scenario_file_config", "scenario_names"]
