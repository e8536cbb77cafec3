import numpy as np
import pytest

from corca_env.config import ConfigError, RobotConfig, ScenarioConfig
from corca_env.scenarios import build_scenario, scenario_file_config, scenario_names

RADIUS = RobotConfig().radius_m


def _spec(name: str, seed: int = 0, **params: object):
    data = scenario_file_config(name)["scenario"]
    config = ScenarioConfig(name=data["name"], params={**data.get("params", {}), **params})
    return build_scenario(config, RADIUS, np.random.default_rng(seed))


def test_all_registered_scenarios_are_present() -> None:
    assert set(scenario_names()) >= {
        "antipodal", "antipodal_jittered", "corridor_headon", "crossing",
        "doorway", "overtaking", "random_arena", "roaming",
    }  # fmt: skip


@pytest.mark.parametrize("name", scenario_names())
def test_scenarios_are_valid_and_seeded(name: str) -> None:
    a, b = _spec(name, seed=3), _spec(name, seed=3)
    assert a.num_robots == 8
    np.testing.assert_array_equal(a.starts, b.starts)
    np.testing.assert_array_equal(a.waypoints, b.waypoints)


def test_antipodal_exact_is_symmetric_and_jittered_is_not() -> None:
    exact = _spec("antipodal")
    np.testing.assert_allclose(exact.waypoints[:, 0], -exact.starts[:, :2], atol=1e-12)
    jittered = _spec("antipodal_jittered", seed=1)
    assert not np.allclose(jittered.starts[:, :2], exact.starts[:, :2])
    assert np.max(np.abs(jittered.starts[:, :2] - exact.starts[:, :2])) <= 0.05


def test_robot_count_is_configurable() -> None:
    assert _spec("random_arena", num_robots=32).num_robots == 32
    assert _spec("crossing", num_robots=12).num_robots == 12


def test_roaming_first_goals_are_distinct_and_nobodys_start() -> None:
    spec = _spec("roaming")
    assert not spec.episodic and spec.duration_s == 3600.0
    assert spec.waypoint_pool is not None and len(spec.waypoint_pool) == 16
    goals = spec.waypoints[:, 0]
    assert len(np.unique(goals.round(9), axis=0)) == 8
    gaps = np.hypot(*(goals[:, None] - spec.starts[None, :, :2]).transpose(2, 0, 1))
    assert gaps.min() > 1.0


def test_overtaking_has_mixed_speeds_and_reversed_goal_order() -> None:
    spec = _spec("overtaking")
    assert spec.max_speeds_mps[0] == 0.3 and np.isinf(spec.max_speeds_mps[-1])
    order_start = np.argsort(spec.starts[:, 0])
    order_goal = np.argsort(spec.waypoints[:, 0, 0])
    np.testing.assert_array_equal(order_start, order_goal[::-1])


def test_doorway_gap_admits_one_robot_not_two() -> None:
    spec = _spec("doorway")
    gap = spec.walls[-1, 0, 1] - spec.walls[-2, 1, 1]
    assert 2 * RADIUS < gap < 4 * RADIUS


def test_bad_params_are_rejected_with_field() -> None:
    with pytest.raises(ConfigError, match=r"scenario\.params\.num_robots=6"):
        _spec("crossing", num_robots=6)


@pytest.mark.parametrize("seed", range(10))
def test_random_arena_leaves_room_between_parked_robots(seed: int) -> None:
    spec = _spec("random_arena", seed=seed)
    goals = spec.waypoints[:, 0]
    gaps = np.hypot(*(goals[:, None] - goals[None]).transpose(2, 0, 1))
    np.fill_diagonal(gaps, np.inf)
    assert gaps.min() >= 4 * RADIUS + 0.3 - 1e-12  # a robot fits between any two parked ones
    starts = spec.starts[:, :2]
    gaps = np.hypot(*(starts[:, None] - starts[None]).transpose(2, 0, 1))
    np.fill_diagonal(gaps, np.inf)
    assert gaps.min() >= 2 * RADIUS + 0.3 - 1e-12


@pytest.mark.parametrize("seed", [827, 1317])  # the first goal draw of these seeds jams
def test_random_arena_draw_starts_over_when_its_first_points_leave_no_room(seed: int) -> None:
    assert _spec("random_arena", seed=seed).waypoints.shape == (8, 1, 2)


def test_infeasible_random_arena_names_the_field() -> None:
    with pytest.raises(ConfigError, match=r"scenario\.params\.side_m"):
        _spec("random_arena", side_m=3.0)
