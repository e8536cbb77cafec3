"""Route guidance: straight at a goal in view, via the doorway when a wall hides it."""

import numpy as np

from corca_env.policies.goal_seek import preferred_velocities, routed_velocities
from corca_env.policies.routing import route_nodes, route_target, segment_wall_distance

# Two rooms split at x = 0 by a wall with a 1.2 m gap around y = 0.
DIVIDER = np.array([[0.0, -3.0, 0.0, -0.6], [0.0, 0.6, 0.0, 3.0]])
BOX = np.array(
    [[-5.0, -3.0, 5.0, -3.0], [5.0, -3.0, 5.0, 3.0], [5.0, 3.0, -5.0, 3.0], [-5.0, 3.0, -5.0, -3.0]]
)
WALLS = np.vstack((BOX, DIVIDER))
NEAR = np.ones(len(WALLS), dtype=bool)


def test_segment_distance_is_zero_when_crossing_and_exact_otherwise() -> None:
    wall = np.array([[0.0, -1.0, 0.0, 1.0]])
    near = np.ones(1, dtype=bool)
    assert segment_wall_distance(np.array([-1.0, 0.0]), np.array([1.0, 0.0]), wall, near) == 0.0
    d = segment_wall_distance(np.array([-1.0, 2.0]), np.array([1.0, 2.0]), wall, near)
    assert np.isclose(d, 1.0)


def test_nodes_sit_in_the_doorway_and_beside_each_jamb() -> None:
    nodes = {tuple(np.round(p, 9)) for p in route_nodes(WALLS, NEAR, 0.55)}
    for node in ((0.0, -0.05), (0.0, 0.05), (0.55, -0.05), (-0.55, -0.05), (0.55, 0.05)):
        assert node in nodes


def test_goal_in_view_is_steered_at_directly_and_bit_identically() -> None:
    positions = np.array([[-4.0, -2.0], [1.0, 1.0]])
    goals = np.array([[-1.0, 2.0], [4.0, -2.0]])
    speeds = np.array([0.7, 0.3])
    routed = routed_velocities(
        positions, goals, speeds, 1.0, WALLS.reshape(-1, 2, 2), np.ones((2, 6), bool),
        np.full(2, 0.56), np.full(2, 0.44), 0.3,
    )  # fmt: skip
    np.testing.assert_array_equal(routed, preferred_velocities(positions, goals, speeds, 1.0))


def test_goal_behind_the_wall_is_reached_through_the_doorway_once_at_the_wall() -> None:
    far = route_target(np.array([-2.5, -2.0]), np.array([1.5, -2.0]), WALLS, NEAR, 0.56, 0.44, 0.3)
    assert far == (1.5, -2.0, 4.0)  # 2.5 m from the wall: straight on, as without routing
    x, y, length = route_target(
        np.array([-0.8, -2.0]), np.array([1.5, -2.0]), WALLS, NEAR, 0.56, 0.44, 0.3
    )
    assert np.isclose(x, -0.56) and np.isclose(y, -0.04)  # beside the jamb on its own side
    assert length > 2.3  # the route, longer than the straight 2.3 m
    jammed = route_target(np.array([-0.5, 0.6]), np.array([1.5, 0.0]), WALLS, NEAR, 0.56, 0.44, 0.3)
    assert abs(jammed[0]) <= 0.56 + 1e-9 and abs(jammed[1]) < 0.6  # into the gap, off the jamb
