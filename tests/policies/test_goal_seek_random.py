"""Goal seeking with slow-down, and the seeded random policy."""

from collections.abc import Callable

import numpy as np
import pytest

from corca_env.data_types import RobotObservation
from corca_env.policies.base import Policy
from corca_env.policies.goal_seek import GoalSeekPolicy, preferred_velocity
from corca_env.policies.random_policy import RandomPolicy

Obs = Callable[..., RobotObservation]


@pytest.mark.parametrize(
    ("goal", "slowdown", "expected"),
    [
        ((3.0, 4.0), 1.0, (0.42, 0.56)),
        ((0.0, 0.5), 1.0, (0.0, 0.35)),
        ((0.0, -0.25), 1.0, (0.0, -0.175)),
        ((0.0, 0.0), 1.0, (0.0, 0.0)),
        ((0.0, 0.1), 0.0, (0.0, 0.7)),
    ],
)
def test_preferred_velocity_slows_linearly_near_the_goal(
    goal: tuple, slowdown: float, expected: tuple
) -> None:
    v = preferred_velocity((0.0, 0.0), goal, 0.7, slowdown)
    assert v == pytest.approx(expected)


def test_goal_seek_drives_straight_at_the_goal(make_observation: Obs) -> None:
    policy = GoalSeekPolicy()
    assert isinstance(policy, Policy)
    policy.reset(1)
    far = make_observation(goal_world=np.array([0.0, 3.0]), heading_rad=np.pi / 2)
    assert policy.act(far) == pytest.approx((1.0, 0.0))
    near = make_observation(goal_world=np.array([0.0, 0.5]), heading_rad=np.pi / 2, drive="diff")
    assert policy.act(near) == pytest.approx((0.5, 0.0))


def test_goal_seek_rejects_negative_slowdown() -> None:
    with pytest.raises(ValueError, match="slowdown_dist_m"):
        GoalSeekPolicy(slowdown_dist_m=-1.0)


def test_random_policy_is_reproducible_with_a_seed(make_observation: Obs) -> None:
    obs = make_observation()
    policy = RandomPolicy()
    assert isinstance(policy, Policy)
    policy.reset(7)
    first = [policy.act(obs) for _ in range(50)]
    policy.reset(7)
    again = [policy.act(obs) for _ in range(50)]
    policy.reset(8)
    other = [policy.act(obs) for _ in range(50)]
    np.testing.assert_array_equal(first, again)
    assert not np.array_equal(first, other)
    actions = np.array(first)
    assert actions.shape == (50, 2) and (np.abs(actions) <= 1.0).all()
