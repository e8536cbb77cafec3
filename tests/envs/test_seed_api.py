"""PettingZoo's own seed test on every shipped scenario (short episodes, so it runs to the end)."""

import json
import math

import pytest
from pettingzoo.test import parallel_seed_test

import corca_env
from corca_env.scenarios import scenario_names


@pytest.mark.parametrize("scenario", scenario_names())
def test_parallel_seed_test(scenario: str) -> None:
    # 30 control steps, then truncation: the last step's infos carry the episode summary.
    parallel_seed_test(lambda: corca_env.parallel_env(scenario, max_cycles=30), num_cycles=40)


def test_last_step_summary_is_json_without_nan() -> None:
    env = corca_env.parallel_env("roaming", max_cycles=3)
    env.reset(seed=0)
    infos: dict = {}
    while env.agents:
        _, _, _, _, infos = env.step({a: [0.0, 0.0] for a in env.agents})
    summary = infos["robot_0"]["episode"]
    assert summary["success_rate"] is None and summary["time_to_goal_s"] is None
    assert not any(isinstance(v, float) and math.isnan(v) for v in summary.values())
    json.dumps(summary, allow_nan=False)
