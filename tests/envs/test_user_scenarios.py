"""Own scenarios by YAML path, own builders by import path (workers too); strict configs."""

import multiprocessing
import textwrap
from pathlib import Path

import numpy as np
import pytest

import corca_env
from corca_env.config import ConfigError, load_yaml

BUILDER = """
from dataclasses import dataclass

import numpy as np

from corca_env.scenarios.spec import ScenarioSpec, box_polygon, box_walls, facing


@dataclass(frozen=True)
class LineParams:
    num_robots: int = 2
    half_m: float = 3.0


def build(params: LineParams, robot_radius_m: float, rng: np.random.Generator) -> ScenarioSpec:
    h = params.half_m
    starts = np.array([[-h / 2, 0.0], [h / 2, 0.0]])
    return ScenarioSpec(
        name="line", walls=box_walls(-h, -h, h, h), starts=facing(starts, -starts),
        waypoints=-starts[:, None, :], max_speeds_mps=np.full(2, np.inf),
        bounds=(-h, -h, h, h), duration_s=10.0, episodic=True,
        free_space=box_polygon(-h, -h, h, h),
    )
"""


def _write_user_scenario(folder: Path) -> Path:
    (folder / "my_builder.py").write_text(BUILDER, encoding="utf-8")
    path = folder / "line.yaml"
    path.write_text(
        "scenario:\n  name: my_builder.py:build\n  params: {num_robots: 2, half_m: 3.0}\n",
        encoding="utf-8",
    )
    return path


def test_own_yaml_outside_the_package(tmp_path: Path) -> None:
    path = tmp_path / "mine.yaml"
    path.write_text(
        "scenario:\n  name: crossing\n  params: {num_robots: 4, arm_length_m: 5.0}\n",
        encoding="utf-8",
    )
    for env in (corca_env.parallel_env(str(path)), corca_env.parallel_env(path),
                corca_env.make(str(path))):  # fmt: skip
        env.reset(seed=0)
        assert env.num_robots == 4 and env.metadata["name"] == "corca_mine_v0"
    config = corca_env.config_from_file(path)
    assert config.scenario.params["arm_length_m"] == 5.0
    with pytest.raises(ConfigError, match="no such file"):
        corca_env.parallel_env(str(tmp_path / "missing.yaml"))


def _build_in_worker(path: str) -> list[float]:
    env = corca_env.parallel_env(path)
    env.reset(seed=0)
    return env.spec.starts[:, 0].tolist()


def test_own_builder_found_in_a_spawned_worker(tmp_path: Path) -> None:
    path = _write_user_scenario(tmp_path)
    here = _build_in_worker(str(path))
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        there = pool.apply(_build_in_worker, (str(path),))
    assert here == there == [-1.5, 1.5]


def test_bad_builder_paths(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text("scenario: {name: 'no_such_module_xyz:f'}\n", encoding="utf-8")
    with pytest.raises(ConfigError, match="cannot import 'no_such_module_xyz'"):
        corca_env.parallel_env(path)


@pytest.mark.parametrize("bad", [3, [], "crossing", {"scenario": {}}])
def test_config_must_be_an_envconfig(bad: object) -> None:
    with pytest.raises(ConfigError, match="expected an EnvConfig"):
        corca_env.parallel_env(config=bad)  # type: ignore[arg-type]


def test_scenario_none_is_a_config_error() -> None:
    with pytest.raises(ConfigError, match="expected a registered scenario name"):
        corca_env.parallel_env(None)  # type: ignore[arg-type]


def test_duplicate_yaml_key_names_key_and_line(tmp_path: Path) -> None:
    path = tmp_path / "dup.yaml"
    path.write_text(
        textwrap.dedent(
            """\
            scenario:
              name: crossing
              name: doorway
            """
        ),
        encoding="utf-8",
    )
    with pytest.raises(
        ConfigError, match=r"duplicate key 'name' on line 3 \(first given on line 2"
    ):
        load_yaml(path)


def test_numpy_scalars_accepted_strings_bytes_bools_refused() -> None:
    env = corca_env.parallel_env(
        "crossing", scenario_params={"num_robots": np.int64(8), "arm_length_m": np.float32(6.0)}
    )
    assert env.num_robots == 8
    for bad in ("8", b"8", True, 8.0):
        with pytest.raises(ConfigError, match="num_robots"):
            corca_env.parallel_env("crossing", scenario_params={"num_robots": bad})
    for bad in ("6.0", b"6", True, np.bool_(True), 10**400):
        with pytest.raises(ConfigError, match="arm_length_m"):
            corca_env.parallel_env("crossing", scenario_params={"arm_length_m": bad})
