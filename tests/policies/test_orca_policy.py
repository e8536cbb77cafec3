"""OrcaPolicy on hand-built observations, the batched kernel, and a small holonomic run."""

import dataclasses
from collections.abc import Callable

import numpy as np
import pytest

from corca_env.data_types import RobotObservation
from corca_env.policies.base import Policy
from corca_env.policies.drive import tracking_error_bound
from corca_env.policies.goal_seek import GoalSeekPolicy
from corca_env.policies.orca import (
    ObstacleSet,
    OrcaParams,
    OrcaPolicy,
    compute_new_velocities,
    compute_velocity,
)
from corca_env.policies.orca.lines import WallCache

Obs = Callable[..., RobotObservation]

NEIGHBOR_REL = np.array([[1.2, 0.1, -0.5, 0.0, 0.402], [2.0, -1.0, 0.0, 0.3, 0.3]])
WALL = np.array([[[0.8, -2.0], [0.8, 2.0]]])


def test_is_a_policy_and_goal_seeks_when_alone(make_observation: Obs) -> None:
    policy = OrcaPolicy()
    assert isinstance(policy, Policy)
    policy.reset(0)
    obs = make_observation(velocity_world=np.array([0.7, 0.0]))
    np.testing.assert_allclose(policy.act(obs), GoalSeekPolicy().act(obs), atol=1e-12)


def test_an_unknown_drive_is_refused_by_name(make_observation: Obs) -> None:
    obs = dataclasses.replace(make_observation(), drive="tank")
    with pytest.raises(ValueError, match="drive='tank' is not allowed"):
        OrcaPolicy().act(obs)


@pytest.mark.parametrize(("drive", "extra"), [("omni", 0.0), ("diff", 0.07)])
def test_uses_own_observation_with_absolute_neighbours_and_margins(
    make_observation: Obs, drive: str, extra: float
) -> None:
    obs = make_observation(
        drive=drive,
        position_world=np.array([1.0, 2.0]),
        velocity_world=np.array([0.3, 0.1]),
        neighbors=NEIGHBOR_REL,
        walls=WALL + np.array([1.0, 2.0]),
    )
    absolute = NEIGHBOR_REL.copy()
    absolute[:, :2] += obs.position_world
    pref = np.array([0.7 * 4 / np.hypot(4, 2), -0.7 * 2 / np.hypot(4, 2)])
    expected = compute_velocity(
        obs.position_world,
        obs.velocity_world,
        pref,
        0.402 + 0.05 + extra,
        0.7,
        absolute,
        list(obs.walls),
        OrcaParams(),
        0.1,
    )
    straight = OrcaParams(route_around_walls=False)  # the wall hides the goal: no route here
    got = OrcaPolicy(straight).desired_velocity(obs)
    np.testing.assert_allclose(got, expected, atol=1e-12)
    assert extra == pytest.approx(0.0 if drive == "omni" else tracking_error_bound(0.7, 0.1))
    np.testing.assert_array_equal(NEIGHBOR_REL[:, :2], [[1.2, 0.1], [2.0, -1.0]])


def test_radius_and_speed_overrides(make_observation: Obs) -> None:
    obs = make_observation(neighbors=NEIGHBOR_REL)
    params = OrcaParams(radius=0.3, safety_margin_m=0.0, max_speed=0.5, slowdown_dist_m=0.0)
    absolute = NEIGHBOR_REL.copy()
    expected = compute_velocity((0, 0), (0, 0), (0.5, 0), 0.3, 0.5, absolute, [], params, 0.1)
    np.testing.assert_allclose(OrcaPolicy(params).desired_velocity(obs), expected, atol=1e-12)


def test_wall_obstacle_set_is_rebuilt_only_when_walls_change() -> None:
    cache = WallCache()
    first = cache.get(WALL)
    assert cache.get(WALL.copy()) is first
    moved = cache.get(WALL + 0.1)
    assert moved is not first
    cache.clear()
    assert cache.get(WALL + 0.1) is not moved


def test_perturbation_is_seeded(make_observation: Obs) -> None:
    obs = make_observation(neighbors=NEIGHBOR_REL)
    a, b = (
        OrcaPolicy(OrcaParams(perturbation_mps=0.05)),
        OrcaPolicy(OrcaParams(perturbation_mps=0.05)),
    )
    a.reset(3)
    b.reset(3)
    first = [a.desired_velocity(obs) for _ in range(5)]
    np.testing.assert_array_equal(first, [b.desired_velocity(obs) for _ in range(5)])
    plain = OrcaPolicy().desired_velocity(obs)
    assert not np.allclose(first[0], plain)
    assert np.linalg.norm(first[0] - plain) < 0.2


def test_batched_kernel_equals_independent_calls() -> None:
    rng = np.random.default_rng(4)
    n, k = 6, 5
    states = np.column_stack(
        [rng.uniform(-2, 2, (n, 4)), rng.uniform(-1, 1, (n, 2)), np.full(n, 0.3), np.full(n, 0.8)]
    )
    neighbors = np.column_stack([rng.uniform(-3, 3, (n * k, 4)), np.full(n * k, 0.3)])
    neighbors = neighbors.reshape(n, k, 5)
    counts = np.array([0, 1, 5, 3, 5, 2])
    box = ObstacleSet.from_polygons([[[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]])
    p = OrcaParams()
    shares = np.full((n, k), 0.5)
    args = (box.vertices, box.links, p.neighbor_dist, p.max_neighbors, 2.0, 2.0, 0.1)
    batch = compute_new_velocities(states, neighbors, counts, shares, *args)
    for i in range(n):
        s = states[i]
        single = compute_velocity(
            s[0:2], s[2:4], s[4:6], s[6], s[7], neighbors[i, : counts[i]], box, p, 0.1
        )
        np.testing.assert_array_equal(batch[i], single)
    # Robot 0 depends on nothing of the others: change everything else, keep its output.
    other = states.copy()
    other[1:] += 1.0
    padded = neighbors.copy()
    padded[0] = 99.0
    padded[1:] += 0.5
    again = compute_new_velocities(other, padded, counts, shares, *args)
    np.testing.assert_array_equal(again[0], batch[0])


def test_segments_and_two_vertex_polygons_agree() -> None:
    segments = np.array([[[0.0, 0.0], [1.0, 0.5]], [[2.0, 2.0], [2.0, 3.0]]])
    a = ObstacleSet.from_segments(segments)
    b = ObstacleSet.from_polygons(list(segments))
    np.testing.assert_allclose(a.vertices, b.vertices)
    np.testing.assert_array_equal(a.links, b.links)


@pytest.mark.parametrize(
    "bad", [np.zeros((1, 2)), np.zeros((3, 3)), np.array([[0.0, 0.0], [0.0, 0.0]])]
)
def test_bad_obstacles_are_rejected(bad: np.ndarray) -> None:
    with pytest.raises(ValueError, match="obstacle 0"):
        ObstacleSet.from_polygons([bad])


def test_box_convexity() -> None:
    ccw = ObstacleSet.from_polygons([[[0, 0], [1, 0], [1, 1], [0, 1]]])
    assert ccw.links[:, 2].tolist() == [1, 1, 1, 1]
    notch = ObstacleSet.from_polygons([[[0, 0], [2, 0], [1, 0.5], [2, 1], [0, 1]]])
    assert notch.links[:, 2].tolist() == [1, 1, 0, 1, 1]


def test_holonomic_antipodal_circle_never_overlaps(make_observation: Obs) -> None:
    n, radius, dt = 8, 0.402, 0.1
    angle = np.linspace(0, 2 * np.pi, n, endpoint=False) + 0.01 * np.arange(n)
    pos = 3.0 * np.column_stack([np.cos(angle), np.sin(angle)])
    goals, vel = -pos, np.zeros((n, 2))
    walls = np.array([[[-4.5, 3.6], [4.5, 3.6]]])
    policies = [OrcaPolicy() for _ in range(n)]
    for i, policy in enumerate(policies):
        policy.reset(i)
    closest = np.inf
    for _ in range(250):
        new = []
        for i in range(n):
            rel = np.column_stack([pos - pos[i], vel, np.full(n, radius)])
            obs = make_observation(
                position_world=pos[i],
                velocity_world=vel[i],
                goal_world=goals[i],
                neighbors=np.delete(rel, i, axis=0),
                walls=walls,
            )
            new.append(policies[i].desired_velocity(obs))
        vel = np.array(new)
        pos = pos + vel * dt
        gaps = np.linalg.norm(pos[:, None] - pos[None], axis=-1) + np.eye(n) * 1e9
        closest = min(closest, gaps.min())
        assert (pos[:, 1] <= 3.6 - radius + 1e-6).all()
    assert closest >= 2 * radius
    # Symmetric circles deadlock under plain ORCA (docs/corca-study.md); progress is made.
    assert np.linalg.norm(pos - goals, axis=1).mean() < 5.0


def test_responsibility_scales_the_share_of_the_avoidance() -> None:
    from corca_env.policies.orca.velocity import compute_lines

    p = OrcaParams()
    own_v = np.array([0.5, 0.0])
    neighbor = np.array([[2.0, 0.1, -0.5, 0.0, 0.4]])
    half, _ = compute_lines([0.0, 0.0], own_v, 0.4, 0.7, neighbor, [], p, 0.1)
    most, _ = compute_lines([0.0, 0.0], own_v, 0.4, 0.7, neighbor, [], p, 0.1, responsibility=[0.8])
    np.testing.assert_allclose(most[0, :2] - own_v, 1.6 * (half[0, :2] - own_v), atol=1e-12)
    np.testing.assert_array_equal(most[0, 2:], half[0, 2:])
    default = compute_velocity([0.0, 0.0], own_v, own_v, 0.4, 0.7, neighbor, [], p, 0.1)
    explicit = compute_velocity(
        [0.0, 0.0], own_v, own_v, 0.4, 0.7, neighbor, [], p, 0.1, responsibility=[0.5]
    )
    np.testing.assert_array_equal(default, explicit)
    with pytest.raises(ValueError, match="responsibility"):
        compute_velocity(
            [0.0, 0.0], own_v, own_v, 0.4, 0.7, neighbor, [], p, 0.1, responsibility=[1.5]
        )
