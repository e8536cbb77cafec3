import numpy as np

from corca_env.config import PerceptionConfig
from corca_env.sensors.neighbors import RangePerception

POS = np.array([[0.0, 0.0], [3.0, 0.0], [1.0, 0.0], [9.0, 0.0]])
VEL = np.array([[0.1, 0.0], [0.0, 0.2], [-0.3, 0.0], [0.0, 0.0]])
RADII = np.full(4, 0.4)


def _perceive(config: PerceptionConfig, walls: np.ndarray | None = None, seed: int = 0):
    visible = np.ones(4, dtype=bool)
    walls = np.zeros((0, 2, 2)) if walls is None else walls
    return RangePerception(config).perceive(
        POS, VEL, RADII, visible, walls, np.random.default_rng(seed)
    )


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
