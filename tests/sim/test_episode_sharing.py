"""The core shares its slowly changing arrays with each step's results instead of copying them.

Goals, parked and live flags, contacts and goal counts are read-only and replaced when they
change; so a result kept from an earlier step must keep its values, and no one can write into
the core through it.
"""

import numpy as np
import pytest

import corca_env
from corca_env.policies.team import make_team, policy_seeds


def _run(scenario: str, until: str, **config: object) -> list:
    """ORCA steps of ``scenario`` up to the first one where ``until`` is true of some robot."""
    env = corca_env.parallel_env(scenario, **config)
    env.reset(seed=3)
    team = make_team("orca")
    team.reset(dict(zip(env.agents, policy_seeds(3, len(env.agents)), strict=True)))
    steps = []
    while env.agents and len(steps) < 3000:
        steps.append(env.step_array(team.act_batch(env.observation_batch())))
        if getattr(steps[-1], until).any():
            return steps
    raise AssertionError(f"no step with {until} in {len(steps)} steps")


def test_goals_and_counts_kept_from_an_earlier_step_do_not_follow_later_arrivals() -> None:
    steps = _run("roaming", "goals_reached")
    first, last = steps[0], steps[-1]
    assert not first.goals_reached.any()
    assert not np.array_equal(first.record.goals_world, last.record.goals_world)


def test_parked_and_live_flags_kept_from_an_earlier_step_do_not_follow_later_ones() -> None:
    steps = _run("random_arena", "at_goal")
    assert not steps[-2].at_goal.any() and not steps[-2].record.at_goal.any()
    steps = _run("random_arena", "terminated", finish_mode="remove")  # a robot leaves after it
    assert steps[-1].acted.all() and steps[-1].record.active.all()


@pytest.mark.parametrize(
    "field", ["acted", "at_goal", "goals_reached", "record.goals_world", "record.active"]
)
def test_shared_result_arrays_are_read_only(field: str) -> None:
    step = _run("roaming", "goals_reached")[0]
    value = step
    for name in field.split("."):
        value = getattr(value, name)
    with pytest.raises(ValueError, match="read-only"):
        value[0] = value[0]
