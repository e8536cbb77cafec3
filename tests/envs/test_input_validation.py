import numpy as np
import pytest

import corca_env
from corca_env.config import ConfigError
from corca_env.scenarios.spec import ScenarioSpec, box_walls


@pytest.fixture
def env() -> corca_env.CorcaParallelEnv:
    env = corca_env.parallel_env("crossing")
    env.reset(seed=0)
    return env


def _actions(env: corca_env.CorcaParallelEnv) -> dict[str, np.ndarray]:
    return {a: np.zeros(2, dtype=np.float32) for a in env.agents}


def test_wrong_shape_names_the_agent(env: corca_env.CorcaParallelEnv) -> None:
    actions = _actions(env)
    actions["robot_3"] = np.zeros(3)
    with pytest.raises(ValueError, match=r"robot_3=.* has shape \(3,\)"):
        env.step(actions)


def test_nan_action_names_the_agent(env: corca_env.CorcaParallelEnv) -> None:
    actions = _actions(env)
    actions["robot_5"] = np.array([np.nan, 0.0])
    with pytest.raises(ValueError, match=r"robot_5=.* is not finite"):
        env.step(actions)


def test_unknown_and_missing_agents(env: corca_env.CorcaParallelEnv) -> None:
    actions = _actions(env)
    actions["robot_99"] = np.zeros(2)
    with pytest.raises(ValueError, match="agent 'robot_99', which is not live"):
        env.step(actions)
    actions = _actions(env)
    del actions["robot_2"]
    with pytest.raises(ValueError, match=r"no action for live agents \['robot_2'\]"):
        env.step(actions)


def test_out_of_range_actions_are_clipped(env: corca_env.CorcaParallelEnv) -> None:
    env.step({a: np.array([5.0, 0.0]) for a in env.agents})
    clipped = env.robot_observation("robot_0")
    other = corca_env.parallel_env("crossing")
    other.reset(seed=0)
    other.step({a: np.array([1.0, 0.0]) for a in other.agents})
    np.testing.assert_array_equal(
        clipped.position_world, other.robot_observation("robot_0").position_world
    )


def test_unknown_config_key_has_dotted_path_and_hint() -> None:
    with pytest.raises(
        ConfigError, match=r"unknown key 'sonar\.range_mx_m'; did you mean 'range_max_m'"
    ):
        corca_env.parallel_env("crossing", sonar={"range_mx_m": 4.0})
    with pytest.raises(ConfigError, match=r"scenario\.params\.radus_m'; did you mean 'radius_m'"):
        corca_env.parallel_env("antipodal", scenario_params={"radus_m": 3.0})


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"sim": {"dt_s": 0.0}}, r"sim\.dt_s=0\.0 is not allowed"),
        ({"sim": {"dt_s": "fast"}}, r"sim\.dt_s='fast' is not allowed: expected a number"),
        ({"robot": {"drive": "tank"}}, r"robot\.drive='tank' is not allowed"),
        ({"robot": {"length_m": -1.0}}, r"robot\.length_m=-1\.0 is not allowed"),
        ({"sonar": {"model": "laser"}}, r"sonar\.model='laser'"),
        ({"finish_mode": "vanish"}, r"finish_mode='vanish'"),
        ({"reward": {"passing_range_m": 0.0}}, r"reward\.passing_range_m=0\.0 is not allowed"),
        ({"reward": {"clearance_m": -0.1}}, r"reward\.clearance_m=-0\.1 is not allowed"),
        ({"scenario_params": {"radius_m": 0.5}}, r"starts of robot_\d .* overlap"),
        ({"scenario_params": {"wall_margin_m": 0.2}}, r"start of robot_\d .* is inside a wall"),
    ],
)
def test_impossible_values_are_rejected(overrides: dict, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        corca_env.parallel_env("antipodal", **overrides)


def test_unknown_scenario_has_hint() -> None:
    with pytest.raises(ConfigError, match="did you mean 'crossing'"):
        corca_env.parallel_env("crosing")


def test_goal_inside_a_wall_is_rejected() -> None:
    spec = ScenarioSpec(
        name="hand_made",
        walls=box_walls(-3, -3, 3, 3),
        starts=np.array([[0.0, 0.0, 0.0], [-1.5, 0.0, 0.0]]),
        waypoints=np.array([[[2.9, 0.0]], [[1.0, 1.0]]]),
        max_speeds_mps=np.full(2, 0.7),
        bounds=(-3, -3, 3, 3),
        duration_s=10.0,
        episodic=True,
    )
    with pytest.raises(ConfigError, match=r"goal of robot_0 \[2.9, 0.0\] is inside a wall"):
        spec.validate(0.438)


def test_step_array_checks_shape_and_values(env: corca_env.CorcaParallelEnv) -> None:
    with pytest.raises(ValueError, match=r"shape \(7, 2\): expected \(8, 2\)"):
        env.step_array(np.zeros((7, 2)))
    actions = np.zeros((8, 2))
    actions[4, 1] = np.inf
    with pytest.raises(ValueError, match=r"robot_4=\[0.0, inf\] is not finite"):
        env.step_array(actions)
    with pytest.raises(ValueError, match=r"shape \(8, 3\): expected \(8, 2\)"):
        env.step_array(np.zeros((8, 3)))


@pytest.mark.parametrize("seed", [-1, 1.5, "3", True])
def test_reset_refuses_seeds_that_are_not_non_negative_integers(seed: object) -> None:
    env = corca_env.parallel_env("antipodal")
    with pytest.raises(ValueError, match=r"seed=.* expected None or an integer >= 0"):
        env.reset(seed=seed)  # type: ignore[arg-type]
    env.reset(seed=np.int64(3))


def test_per_robot_teams_pickle() -> None:
    import pickle

    from corca_env.policies.team import make_team

    team = make_team("random")
    team.reset({"robot_0": 1})
    twin = pickle.loads(pickle.dumps(team))
    env = corca_env.parallel_env("antipodal")
    env.reset(seed=0)
    batch = env.observation_batch()
    team.reset({a: 1 for a in batch.agents})
    twin.reset({a: 1 for a in batch.agents})
    np.testing.assert_array_equal(team.act_batch(batch), twin.act_batch(batch))
