import math

import numpy as np
import pytest

from corca_env.config import RobotConfig, SonarConfig
from corca_env.physics.robot import footprint_corners
from corca_env.sensors.grid import near_pairs
from corca_env.sensors.sonar import HEADINGS_DEG, MOUNTS_BODY_M, SonarRing

CORNERS = footprint_corners(RobotConfig())
REACH = RobotConfig().radius_m
NO_WALLS = np.zeros((0, 4))


def _scan(poses: list[list[float]], walls: np.ndarray = NO_WALLS, **sonar: float) -> np.ndarray:
    ring = SonarRing(SonarConfig(**sonar))
    poses_arr = np.array(poses, dtype=float)
    visible = np.ones(len(poses_arr), dtype=bool)
    offsets, candidates, _ = near_pairs(poses_arr[:, :2], visible, ring.reach_m + REACH)
    return ring.scan(
        poses_arr, offsets, candidates, walls, CORNERS, REACH, np.random.default_rng(0)
    )


def test_wall_two_metres_ahead_reads_two_metres() -> None:
    # transducer 3 sits at x = 0.245 m and points 10 degrees left of forward
    mount_x = MOUNTS_BODY_M[3, 0]
    angle = math.radians(HEADINGS_DEG[3])
    wall_x = mount_x + 2.0 * math.cos(angle)
    walls = np.array([[wall_x, -10.0, wall_x, 10.0]])
    ranges = _scan([[0.0, 0.0, 0.0]], walls)
    assert ranges[0, 3] == pytest.approx(2.0, abs=1e-6)


def test_no_hit_reads_max_range() -> None:
    ranges = _scan([[0.0, 0.0, 0.3]])
    assert np.all(ranges == 5.0)


def test_robot_never_sees_itself_and_sees_the_face_of_another() -> None:
    robot = RobotConfig()
    # a second robot 1.2 m ahead, facing back: its front face is at 1.2 - (offset + length/2)
    ranges = _scan([[0.0, 0.0, 0.0], [1.2, 0.0, math.pi]])
    face = 1.2 - (robot.footprint_offset_m + robot.length_m / 2)
    expected = (face - MOUNTS_BODY_M[3, 0]) / math.cos(math.radians(10.0))
    assert ranges[0, 3] == pytest.approx(expected, abs=1e-9)
    assert ranges[0, 4] == pytest.approx(expected, abs=1e-9)
    assert np.all(ranges[0, 8:] == 5.0)  # rear ring sees nothing: itself is ignored


def test_blind_zone_reads_min_range() -> None:
    walls = np.array([[0.3, -1.0, 0.3, 1.0]])
    ranges = _scan([[0.0, 0.0, 0.0]], walls)
    assert ranges[0, 3] == pytest.approx(0.1)


def test_cone_reports_the_nearest_return() -> None:
    # an obstacle 15 degrees right of transducer 3's axis is missed by the single ray
    walls = np.array([[1.5, -0.6, 1.5, -0.4]])
    single = _scan([[0.0, 0.0, 0.0]], walls)
    cone = _scan([[0.0, 0.0, 0.0]], walls, model="cone", cone_rays=7)
    assert single[0, 4] > cone[0, 4]
    assert np.all(cone <= single + 1e-12)


def test_noise_and_dropout_are_seeded() -> None:
    ring = SonarRing(SonarConfig(noise_std_m=0.05, dropout_prob=0.2))
    poses = np.array([[0.0, 0.0, 0.0]])
    walls = np.array([[2.0, -10.0, 2.0, 10.0]])
    offsets, candidates, _ = near_pairs(poses[:, :2], np.ones(1, bool), 6.0)
    args = (poses, offsets, candidates, walls, CORNERS, REACH)
    a = ring.scan(*args, np.random.default_rng(4))
    b = ring.scan(*args, np.random.default_rng(4))
    c = ring.scan(*args, np.random.default_rng(5))
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    assert np.all((a >= 0.1) & (a <= 5.0))
