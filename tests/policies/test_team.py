import numpy as np
import pytest

import corca_env
from corca_env.policies.registry import make_policy
from corca_env.policies.team import PerRobotTeam, make_team


@pytest.mark.parametrize("drive", ["diff", "omni"])
def test_batched_orca_equals_one_instance_per_robot(drive: str) -> None:
    envs = [
        corca_env.parallel_env("crossing", robot={"drive": drive}, duration_s=15.0)
        for _ in range(2)
    ]
    teams = [make_team("orca"), PerRobotTeam(lambda: make_policy("orca"))]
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


def test_a_row_depends_only_on_that_robots_observation() -> None:
    env = corca_env.parallel_env("crossing")
    env.reset(seed=0)
    team = make_team("orca")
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
    np.testing.assert_array_equal(team.act_batch(scrambled)[0], reference[0])


def test_unknown_policy_fails_early() -> None:
    with pytest.raises(ValueError, match="unknown policy"):
        make_team("orka")
