import numpy as np

import corca_env
from corca_env.config import MonitorConfig
from corca_env.data_types import EpisodeSetup, StepRecord
from corca_env.metrics import EpisodeMetrics
from corca_env.metrics.group_stall import GroupStallMonitor

DT = 0.1


def _metrics(starts: np.ndarray) -> EpisodeMetrics:
    n = len(starts)
    setup = EpisodeSetup(
        dt_s=DT, radii_m=np.full(n, 0.4), max_speeds_mps=np.full(n, 0.7),
        starts_world=starts, episodic=True,
    )  # fmt: skip
    return EpisodeMetrics(MonitorConfig(), setup)


def _record(step: int, pos: np.ndarray, vel: np.ndarray, goals: np.ndarray) -> StepRecord:
    n = len(pos)
    return StepRecord(
        time_s=step * DT, positions_world=pos, velocities_world=vel,
        turn_rates_radps=np.zeros(n), goals_world=goals, at_goal=np.zeros(n, bool),
        active=np.ones(n, bool), arrived=np.zeros(n, bool), touching=np.zeros(n, bool),
        new_robot_contacts=0, new_wall_contacts=0,
    )  # fmt: skip


def test_a_jittering_standoff_is_a_group_stall_but_no_deadlock() -> None:
    # two robots face to face 0.9 m apart, each heading for the other's side, dithering at
    # +-0.3 m/s (above v_halt) around their spot for 30 s: never halted, one group stall
    starts = np.array([[0.0, 0.0], [0.9, 0.0]])
    goals = np.array([[5.0, 0.0], [-4.0, 0.0]])
    metrics = _metrics(starts)
    for step in range(1, 301):
        sign = 1.0 if step % 2 else -1.0
        pos = starts + np.array([[0.015 * sign, 0.0], [-0.015 * sign, 0.0]])
        vel = np.array([[0.3 * sign, 0.0], [-0.3 * sign, 0.0]])
        metrics.update(_record(step, pos, vel, goals))
    summary = metrics.summary()
    assert summary["deadlocks"] == 0 and summary["halts_multiple_overlapping"] == 0
    assert summary["group_stalls"] == 1
    # both stalled (and grouped) from t_deadlock_s = 10 s to the end: 2 robots x 20 s
    assert summary["group_stall_time_s"] == summary["stall_time_s"] == 40.0


def test_a_robot_waiting_alone_is_no_group_stall() -> None:
    starts = np.array([[0.0, 0.0], [5.0, 0.0]])
    goals = np.array([[3.0, 0.0], [5.0, 5.0]])
    metrics = _metrics(starts)
    for step in range(1, 301):  # robot 0 waits (stalled), robot 1 drives to its goal
        pos = np.array([[0.0, 0.0], [5.0, min(step * 0.05, 5.0)]])
        vel = np.array([[0.0, 0.0], [0.0, 0.5 if step < 100 else 0.0]])
        metrics.update(_record(step, pos, vel, goals))
    summary = metrics.summary()
    assert summary["stalls"] >= 1 and summary["group_stalls"] == 0


def test_two_stalled_robots_far_apart_are_no_group() -> None:
    monitor = GroupStallMonitor(np.full(3, 1.1))
    positions = np.array([[0.0, 0.0], [5.0, 0.0], [10.0, 0.0]])
    assert not monitor.update(positions, np.array([True, True, True])).any()
    assert monitor.group_stalls == 0


def test_a_group_is_counted_once_while_it_lasts_and_again_after_it_ends() -> None:
    monitor = GroupStallMonitor(np.full(3, 1.1))
    together = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])  # a chain: one group of three
    for _ in range(5):
        assert monitor.update(together, np.ones(3, bool)).all()
    assert monitor.group_stalls == 1 and monitor.group_stall_steps == 15
    monitor.update(together, np.zeros(3, bool))
    monitor.update(together, np.array([True, True, False]))
    assert monitor.group_stalls == 2


def test_group_stalls_reach_the_env_summary_and_infos() -> None:
    env = corca_env.parallel_env("corridor_headon", max_cycles=5)
    env.reset(seed=0)
    while env.agents:
        _, _, _, _, infos = env.step({a: np.zeros(2) for a in env.agents})
    info = next(iter(infos.values()))
    assert "in_group_stall" in info and info["episode"]["group_stalls"] == 0
