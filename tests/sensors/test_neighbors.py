import numpy as np

from corca_env.config import PerceptionConfig
from corca_env.sensors.base import SensorInput, SensorScene
from corca_env.sensors.grid import near_pairs
from corca_env.sensors.neighbors import ExactNeighbors

POS = np.array([[0.0, 0.0], [3.0, 0.0], [1.0, 0.0], [9.0, 0.0]])
VEL = np.array([[0.1, 0.0], [0.0, 0.2], [-0.3, 0.0], [0.0, 0.0]])
RADII = np.full(4, 0.4)


def _perceive(config: PerceptionConfig, walls: np.ndarray | None = None, seed: int = 0):
    near = near_pairs(POS, np.ones(4, dtype=bool), config.range_m)
    walls = np.zeros((0, 2, 2)) if walls is None else walls
    sensor = ExactNeighbors(config)
    sensor.reset(SensorScene(walls, RADII, np.zeros((4, 2)), 0.1), np.random.default_rng(seed))
    poses = np.column_stack((POS, np.zeros(4)))
    return sensor.measure(SensorInput(poses, VEL, np.zeros(4), np.ones(4, bool), near), {})


def test_neighbours_within_range_nearest_first() -> None:
    seen = _perceive(PerceptionConfig()).of(0)
    np.testing.assert_array_equal(seen, [[1.0, 0.0, -0.3, 0.0, 0.4], [3.0, 0.0, 0.0, 0.2, 0.4]])


def test_line_of_sight_hides_robots_behind_walls() -> None:
    wall = np.array([[[2.0, -1.0], [2.0, 1.0]]])
    seen = _perceive(PerceptionConfig(line_of_sight=True), wall).of(0)
    assert seen.shape == (1, 5) and seen[0, 0] == 1.0


def test_noise_is_seeded_and_leaves_radius() -> None:
    config = PerceptionConfig(position_noise_std_m=0.05, velocity_noise_std_mps=0.05)
    a, b = _perceive(config, seed=1).of(0), _perceive(config, seed=1).of(0)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a[:, :4], _perceive(PerceptionConfig()).of(0)[:, :4])
    np.testing.assert_array_equal(a[:, 4], 0.4)


def test_grid_search_matches_brute_force_in_a_crowd() -> None:
    rng = np.random.default_rng(3)
    positions = rng.uniform(0.0, 30.0, (200, 2))
    visible = rng.random(200) > 0.1
    offsets, indices, distances = near_pairs(positions, visible, 5.5)
    gaps = np.hypot(*(positions[:, None] - positions[None]).transpose(2, 0, 1))
    for i in range(200):
        expected = np.nonzero((gaps[i] <= 5.5) & visible & visible[i])[0]
        expected = expected[expected != i]
        got = indices[offsets[i] : offsets[i + 1]]
        np.testing.assert_array_equal(got, expected)
        np.testing.assert_allclose(distances[offsets[i] : offsets[i + 1]], gaps[i, expected])


def test_all_pairs_and_grid_search_give_the_same_lists() -> None:
    from corca_env.sensors.grid import SMALL_CROWD, _grid_pairs

    rng = np.random.default_rng(3)
    for _ in range(300):
        n = int(rng.integers(0, SMALL_CROWD + 1))
        positions = rng.uniform(-10.0, 10.0, (n, 2)) * rng.choice([0.1, 1.0, 3.0])
        visible = rng.random(n) < 0.8
        cutoff = float(rng.uniform(0.1, 12.0))
        small = near_pairs(positions, visible, cutoff)
        for ours, grid in zip(small, _grid_pairs(positions, visible, cutoff), strict=True):
            assert ours.dtype == grid.dtype
            np.testing.assert_array_equal(ours, grid)
