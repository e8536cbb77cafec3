import math

import numpy as np
import pytest

from corca_env.config import RobotConfig, SimConfig
from corca_env.physics.world import World

FREE = np.zeros((0, 2, 2))


def _world(starts: list[list[float]], walls: np.ndarray = FREE, drive: str = "diff") -> World:
    starts_arr = np.array(starts, dtype=float)
    return World(
        walls, starts_arr, np.full(len(starts_arr), 0.7), RobotConfig(drive=drive), SimConfig()
    )


def test_driving_v_for_t_seconds_moves_v_t() -> None:
    world = _world([[0.0, 0.0, 0.0]])
    v = 0.5
    for _ in range(20):  # 2 s: the 0.5 m/s^2 ramp reaches 0.5 m/s after 1 s
        world.step(np.array([[v / 0.7, 0.0]]))
    x0 = world.poses[0, 0]
    for _ in range(30):
        world.step(np.array([[v / 0.7, 0.0]]))
    assert world.poses[0, 0] - x0 == pytest.approx(v * 3.0, abs=1e-9)
    assert world.poses[0, 1] == pytest.approx(0.0, abs=1e-12)


def test_acceleration_ramp_matches_the_bound() -> None:
    world = _world([[0.0, 0.0, 0.0]])
    world.step(np.array([[1.0, 0.0]]))
    assert world.velocities[0, 0] == pytest.approx(0.5 * 0.1, abs=1e-12)


def test_speed_and_turn_rate_limits_clip() -> None:
    world = _world([[0.0, 0.0, 0.0], [3.0, 0.0, 0.0]])
    for _ in range(40):
        world.step(np.array([[7.0, 0.0], [0.0, -9.0]]))
    assert np.hypot(*world.velocities[0]) == pytest.approx(0.7, abs=1e-12)
    assert world.turn_rates[1] == pytest.approx(-math.radians(100.0), abs=1e-12)


def test_omni_moves_sideways_in_the_body_frame() -> None:
    world = _world([[0.0, 0.0, math.pi / 2]], drive="omni")
    for _ in range(30):
        world.step(np.array([[0.0, 1.0]]))  # body-left of a robot facing +y is -x
    assert world.velocities[0, 0] == pytest.approx(-0.7, abs=1e-12)
    assert world.velocities[0, 1] == pytest.approx(0.0, abs=1e-12)


def test_one_contact_yields_one_event() -> None:
    walls = np.array([[[2.0, -5.0], [2.0, 5.0]]])
    world = _world([[0.0, 0.0, 0.0]], walls)
    events = []
    for _ in range(80):
        events += world.step(np.array([[1.0, 0.0]]))
    assert len(events) == 1
    assert events[0].robot == 0 and events[0].other == -1
    assert events[0].point_world[0] == pytest.approx(2.0, abs=0.01)
    front = RobotConfig().footprint_offset_m + RobotConfig().length_m / 2
    assert world.poses[0, 0] + front == pytest.approx(2.0, abs=0.005)  # pressed, not through


def test_robot_robot_contact_is_recorded_once_with_both_robots() -> None:
    world = _world([[0.0, 0.0, 0.0], [2.0, 0.0, math.pi]])
    events = []
    for _ in range(40):
        events += world.step(np.array([[0.6, 0.0], [0.6, 0.0]]))
    robot_events = [e for e in events if e.other >= 0]
    assert len(robot_events) == 1
    assert {robot_events[0].robot, robot_events[0].other} == {0, 1}
    assert world.touching().tolist() == [True, True]
