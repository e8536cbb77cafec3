import numpy as np
import pytest

import corca_env
from corca_env.policies.registry import make_policy
from corca_env.policies.team import PerRobotTeam, make_team

ROUTED_ORCA = {"route_around_walls": True}


@pytest.mark.parametrize(
    ("policy", "scenario", "drive", "finish_mode", "params"),
    [
        ("orca", "crossing", "diff", "park", {}),
        ("orca", "crossing", "omni", "park", {}),
        ("corca", "crossing", "diff", "park", {}),
        ("corca", "doorway", "omni", "park", {}),
        ("corca", "antipodal_jittered", "diff", "remove", {}),
        ("orca", "doorway", "diff", "park", ROUTED_ORCA),
        ("corca", "doorway", "diff", "park", {"orca": ROUTED_ORCA}),
    ],
)
def test_batched_team_equals_one_instance_per_robot(
    policy: str, scenario: str, drive: str, finish_mode: str, params: dict
) -> None:
    envs = [
        corca_env.parallel_env(
            scenario, robot={"drive": drive}, duration_s=25.0, finish_mode=finish_mode
        )
        for _ in range(2)
    ]
    teams = [make_team(policy, **params), PerRobotTeam(lambda: make_policy(policy, **params))]
    for env, team in zip(envs, teams, strict=True):
        env.reset(seed=3)
        team.reset(dict.fromkeys(env.agents))
    while envs[0].agents:
        actions = [
            team.act_batch(env.observation_batch()) for env, team in zip(envs, teams, strict=True)
        ]
        np.testing.assert_array_equal(actions[0], actions[1])
        for env, action in zip(envs, actions, strict=True):
            env.step(dict(zip(env.agents, action, strict=True)))


@pytest.mark.parametrize("policy", ["orca", "corca"])
def test_a_row_depends_only_on_that_robots_observation(policy: str) -> None:
    env = corca_env.parallel_env("crossing")
    env.reset(seed=0)
    team = make_team(policy)
    team.reset(dict.fromkeys(env.agents))
    batch = env.observation_batch()
    reference = team.act_batch(batch)
    scrambled = batch.__class__(
        **{
            **batch.__dict__,
            "positions_world": np.vstack(
                (batch.positions_world[:1], batch.positions_world[1:] + 0.7)
            ),
            "velocities_world": np.vstack(
                (batch.velocities_world[:1], -batch.velocities_world[1:] + 0.3)
            ),
            "goals_world": np.vstack((batch.goals_world[:1], batch.goals_world[1:] * 0.0)),
        }
    )
    team.reset(dict.fromkeys(env.agents))  # the same rule state as for the reference
    np.testing.assert_array_equal(team.act_batch(scrambled)[0], reference[0])


def test_batched_corca_refuses_agents_it_was_not_reset_with() -> None:
    env = corca_env.parallel_env("crossing")
    env.reset(seed=0)
    team = make_team("corca")
    team.reset(dict.fromkeys(env.agents[:3]))
    with pytest.raises(ValueError, match=r"agents \['robot_3'.*not given to reset"):
        team.act_batch(env.observation_batch())


def test_unknown_policy_fails_early() -> None:
    with pytest.raises(ValueError, match="unknown policy"):
        make_team("orka")
