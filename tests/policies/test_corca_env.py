"""C-ORCA in the env: the circular four-way case and the doorway clear; switches turn rules off;
the echo brake guard leaves exact perception alone."""

import dataclasses
from typing import Any

import numpy as np
import pytest

import corca_env
from corca_env.evaluation.rollout import EpisodeTask, run_episode
from corca_env.policies.corca import RuleSwitches
from corca_env.policies.corca.params import RuleThresholds
from corca_env.policies.corca.rules.base import constants
from corca_env.policies.corca.rules.close_quarters import echo_obstacles
from corca_env.policies.team import make_team, policy_seeds

FOUR_WAY = {"num_robots": 4, "duration_s": 60.0}
DOORWAY = {"num_robots": 2, "duration_s": 60.0}
NOISY = {"position_noise_std_m": 0.02, "velocity_noise_std_mps": 0.02}
RULES = tuple(f.name for f in dataclasses.fields(RuleSwitches))


def episode(
    scenario: str,
    scenario_params: dict[str, Any],
    policy: str = "corca",
    params: dict[str, Any] | None = None,
    **env: Any,
) -> dict[str, Any]:
    task = EpisodeTask(
        scenario, policy, params or {}, policy, 0, 0, env=env, scenario_params=scenario_params
    )
    return run_episode(task)


@pytest.mark.parametrize("drive", ["diff", "omni"])
@pytest.mark.parametrize("noisy", [False, True])
def test_circular_four_way_yield_clears(drive: str, noisy: bool) -> None:
    env: dict[str, Any] = {"robot": {"drive": drive}}
    if noisy:
        env["perception"] = NOISY
    result = episode("crossing", FOUR_WAY, **env)
    assert result["deadlocks"] == 0
    assert result["robot_contacts"] == 0
    assert result["success_rate"] == 1.0


def test_rules_off_is_orca_and_deadlocks_the_four_way() -> None:
    off = {"rules": dict.fromkeys(RULES, False)}
    assert episode("crossing", FOUR_WAY, params=off)["deadlocks"] >= 1
    assert episode("crossing", FOUR_WAY, policy="orca")["deadlocks"] >= 1


@pytest.mark.parametrize("drive", ["diff", "omni"])
def test_doorway_is_serialized_without_deadlock(drive: str) -> None:
    result = episode("doorway", DOORWAY, robot={"drive": drive})
    assert result["deadlocks"] == 0
    assert result["robot_contacts"] == 0
    assert result["goals_reached"] >= 1  # one robot went through while the other gave way


@pytest.mark.parametrize("drive", ["diff", "omni"])
def test_doorway_clears_completely(drive: str) -> None:
    assert episode("doorway", DOORWAY, robot={"drive": drive})["success_rate"] == 1.0


@pytest.mark.parametrize("scenario", ["crossing", "doorway", "random_arena"])
def test_on_exact_perception_every_echo_is_explained(scenario: str) -> None:
    # every echo within reach lies on a known wall or in a perceived neighbour's disc, so the
    # echo brake guard stops short of the perceived neighbours only: C-ORCA acts as without it
    sim = corca_env.parallel_env(scenario)
    sim.reset(seed=0)
    team = make_team("corca")
    team.reset(dict(zip(sim.agents, policy_seeds(0, len(sim.agents)), strict=True)))
    walls = sim.observation_batch().walls.reshape(-1, 4)
    rules = constants(RuleThresholds())
    for _ in range(300):
        if not sim.agents:
            break
        b = sim.observation_batch()
        table, counts = echo_obstacles(
            b.neighbors, b.neighbor_counts, b.sonar_ranges_m, b.sonar_mounts_body,
            b.positions_world, b.headings_rad, walls, rules,
        )  # fmt: skip
        assert np.array_equal(counts, b.neighbor_counts), b.time_s
        assert np.array_equal(table[:, : b.neighbors.shape[1]], b.neighbors)
        sim.step_array(team.act_batch(b))
