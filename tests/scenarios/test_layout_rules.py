"""Layouts are valid for every seed, or refused at construction naming the parameter."""

import numpy as np
import pytest

import corca_env
from corca_env.config import ConfigError
from corca_env.scenarios import scenario_names


@pytest.mark.parametrize(
    ("scenario", "params", "match"),
    [
        ("crossing", {"arm_length_m": 3.0}, r"arm_length_m=3.0 is not allowed: expected >= 4.1"),
        ("overtaking", {"jitter_m": 0.5}, r"jitter_m=0.5 is not allowed: expected <= 0.31"),
        ("antipodal", {"jitter_m": 2.0}, r"jitter_m=2.0 is not allowed: expected <= "),
        ("roaming", {"waypoints": 12}, r"waypoints=12 is not allowed: expected >= 2 \* num"),
        ("random_arena", {"side_m": 1.4}, r"side_m=1.4 is not allowed: expected > 1.47"),
        ("random_arena", {"side_m": 3.0}, r"side_m=3.0 is not allowed: expected >= "),
        ("antipodal", {"num_robots": 200_000}, r"num_robots=200000 is not allowed"),
    ],
)
def test_refused_at_construction(scenario: str, params: dict, match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        corca_env.parallel_env(scenario, scenario_params=params)


def test_overtaking_jitter_bound_is_tight_and_holds_for_every_seed() -> None:
    env = corca_env.parallel_env("overtaking", scenario_params={"jitter_m": 0.31})
    for seed in range(200):
        env.reset(seed=seed)  # never raises: the bound is the worst case
    with pytest.raises(ConfigError, match=r"jitter_m=0\.32"):
        corca_env.parallel_env("overtaking", scenario_params={"jitter_m": 0.32})


def test_negative_zero_jitter_is_zero() -> None:
    env = corca_env.parallel_env("antipodal", scenario_params={"jitter_m": -0.0})
    env.reset(seed=0)


@pytest.mark.parametrize("scenario", scenario_names())
def test_every_start_and_goal_inside_the_walls(scenario: str) -> None:
    env = corca_env.parallel_env(scenario)
    for seed in range(5):
        env.reset(seed=seed)
        spec = env.spec
        assert spec.free_space is not None
        from corca_env.scenarios.spec import points_in_polygon

        points = np.concatenate((spec.starts[:, :2], spec.waypoints.reshape(-1, 2)))
        assert points_in_polygon(points, spec.free_space).all()


def test_outside_the_walls_is_refused_without_free_space() -> None:
    from corca_env.scenarios.spec import ScenarioSpec, box_walls

    spec = ScenarioSpec(
        name="hand_made",
        walls=box_walls(-3, -3, 3, 3),
        starts=np.array([[0.0, 0.0, 0.0], [5.0, 0.0, 0.0]]),
        waypoints=np.array([[[1.0, 0.0]], [[-1.0, 1.0]]]),
        max_speeds_mps=np.full(2, 0.7),
        bounds=(-3, -3, 3, 3),
        duration_s=10.0,
        episodic=True,
    )
    with pytest.raises(ConfigError, match=r"start of robot_1 \[5.0, 0.0\] is outside the walls"):
        spec.validate(0.438)


def test_draw_failure_names_the_seed() -> None:
    from corca_env.config import ScenarioConfig
    from corca_env.scenarios.arena import RESTARTS
    from corca_env.scenarios.registry import build_scenario

    assert RESTARTS >= 1
    config = ScenarioConfig("antipodal", {"num_robots": 8})
    spec = build_scenario(config, 0.438, np.random.default_rng(3))
    assert spec.num_robots == 8
    bad = ScenarioConfig("antipodal", {"num_robots": 8, "radius_m": 0.5})
    with pytest.raises(ConfigError, match=r"drawn with seed=3"):
        build_scenario(bad, 0.438, np.random.default_rng(3))
