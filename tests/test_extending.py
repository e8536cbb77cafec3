"""What docs/extending.md promises: each kind of extension touches few places, and works."""

import dataclasses
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np

import corca_env
from corca_env.config import RewardConfig
from corca_env.evaluation.report import SUMMARY_KEYS
from corca_env.sensors.base import SensorInput, SensorScene, SensorSuite
from corca_env.sensors.suite import sensor_suite
from corca_env.sim.rewards import REWARD_KERNELS, REWARD_TERMS

POLICY = '''
import numpy as np


class Creep:
    """Drive forward at a tenth of the speed limit, whatever happens."""

    def reset(self, seed=None):
        pass

    def act(self, observation):
        return np.array([0.1, 0.0])
'''

BUILDER = """
from dataclasses import dataclass

import numpy as np

from corca_env.scenarios.spec import ScenarioSpec, box_polygon, box_walls, facing


@dataclass(frozen=True)
class PairParams:
    num_robots: int = 2


def build(params: PairParams, robot_radius_m: float, rng: np.random.Generator) -> ScenarioSpec:
    h = 3.0
    starts = np.array([[-1.5, 0.0], [1.5, 0.0]])
    return ScenarioSpec(
        name="pair", walls=box_walls(-h, -h, h, h), starts=facing(starts, -starts),
        waypoints=-starts[:, None, :], max_speeds_mps=np.full(2, np.inf),
        bounds=(-h, -h, h, h), duration_s=3.0, episodic=True, free_space=box_polygon(-h, -h, h, h),
    )
"""


def test_own_policy_and_own_scenario_through_corca_eval_with_two_workers(tmp_path: Path) -> None:
    (tmp_path / "my_policies.py").write_text(POLICY, encoding="utf-8")
    (tmp_path / "pair_builder.py").write_text(BUILDER, encoding="utf-8")
    scenario = tmp_path / "pair.yaml"
    scenario.write_text(
        "scenario:\n  name: pair_builder.py:build\n  params: {num_robots: 2}\n", encoding="utf-8"
    )
    out = tmp_path / "runs"
    env = {**os.environ, "PYTHONPATH": f"{tmp_path}{os.pathsep}{os.environ.get('PYTHONPATH', '')}"}
    done = subprocess.run(
        [sys.executable, "-m", "corca_env.cli", "eval", "--scenario", str(scenario), "--policy",
         "my_policies:Creep,goal_seek", "--episodes", "2", "--workers", "2", "--out", str(out),
         "--no-video"],
        env=env, capture_output=True, text=True, timeout=600, cwd=tmp_path,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-2000:]
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert set(summary) >= {"my_policies:Creep", "goal_seek"}
    assert summary["my_policies:Creep"]["simulations"] == 2


@dataclasses.dataclass
class NearestWall:
    """A toy sensor: each robot's distance to the nearest known wall (reads earlier readings)."""

    name: str = "nearest_wall"
    cutoff_m: float = 0.0

    def reset(self, scene: SensorScene, rng: np.random.Generator) -> None:
        self.walls = scene.walls

    def measure(self, truth: SensorInput, readings: dict[str, Any]) -> np.ndarray:
        assert "sonar" in readings  # later sensors see the earlier ones' readings
        from corca_env.geometry import point_segment_distance

        return point_segment_distance(truth.poses[:, :2], self.walls).min(axis=1)


def test_a_new_sensor_joins_the_suite() -> None:
    env = corca_env.parallel_env("crossing")
    env.reset(seed=0)
    suite = sensor_suite(env.config, env.num_robots)
    suite = SensorSuite((*suite.sensors, NearestWall()))
    core = env.core
    suite.reset(
        SensorScene(env.spec.walls, core.radii, core.corners_body, 0.1), np.random.default_rng(0)
    )
    readings = suite.measure(core.poses, core.velocities, core.turn_rates, core.active)
    assert set(readings) == {"sonar", "neighbors", "nearest_wall"}
    assert readings["nearest_wall"].shape == (8,) and (readings["nearest_wall"] > 0.3).all()


def test_every_reward_weight_has_its_kernel_and_every_kernel_its_weight() -> None:
    weights = {f.name for f in dataclasses.fields(RewardConfig) if not f.name.endswith("_m")}
    assert set(REWARD_KERNELS) == weights
    assert tuple(REWARD_KERNELS) == REWARD_TERMS
    env = corca_env.parallel_env("antipodal", max_cycles=2)
    env.reset(seed=0)
    _, _, _, _, infos = env.step({a: np.zeros(2) for a in env.agents})
    assert tuple(infos["robot_0"]["reward_terms"]) == REWARD_TERMS


def test_every_scalar_summary_metric_is_aggregated_by_the_reports() -> None:
    env = corca_env.parallel_env("antipodal", max_cycles=3)
    env.reset(seed=0)
    while env.agents:
        env.step({a: np.zeros(2) for a in env.agents})
    summary = env.episode_summary()
    scalars = {k for k, v in summary.items() if not isinstance(v, list)} - {"duration_s"}
    assert scalars == set(SUMMARY_KEYS)
