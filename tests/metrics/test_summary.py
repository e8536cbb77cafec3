"""Episode summary statistics on trajectories whose numbers are known by hand."""

from __future__ import annotations

import math
import pickle

import pytest

from corca_env.config import MonitorConfig
from corca_env.metrics import EpisodeMetrics


def test_summary_on_known_episodic_trajectory(make_script, config) -> None:
    # Robot 0 drives 5 m at 0.5 m/s and waits at its goal; robot 1 drives at 0.26 m/s throughout.
    s = make_script([[0.0, 0.0], [0.0, 3.0]], [[5.0, 0.0], [9.0, 3.0]])
    em = EpisodeMetrics(config, s.setup)
    for k in range(1, 201):
        arrived = [k == 100, False]
        em.update(
            s.step(
                vel=[[0.5 if k <= 100 else 0.0, 0.0], [0.26, 0.0]],
                arrived=arrived,
                robot_contacts=2 if k == 50 else 0,
                wall_contacts=1 if k == 150 else 0,
            )
        )
        s.at_goal[0] = k >= 100
    out = em.summary()
    assert out["duration_s"] == pytest.approx(20.0)
    assert out["max_speed_mps"] == 0.5
    assert out["min_moving_speed_mps"] == 0.26
    assert out["mean_speed_mps"] == pytest.approx((100 * 0.5 + 200 * 0.26) / 400)
    assert out["success_rate"] == 0.5
    assert out["time_to_goal_s"] == pytest.approx(10.0)
    assert out["goals_reached"] == 1
    assert out["goals_per_hour"] == pytest.approx(180.0)
    assert out["path_length_ratio"] == pytest.approx(1.0)
    assert (out["robot_contacts"], out["wall_contacts"]) == (2, 1)
    assert out["contacts_per_hour"] == pytest.approx(3 / 20 * 3600)
    assert out["min_separation_m"] == pytest.approx(math.hypot(3.0, 5.0 - 192 * 0.026))
    assert out["halts_single"] == out["halt_time_s"] == out["stuck_time_s"] == 0
    hist = out["speed_histogram"]
    assert isinstance(hist, list) and len(hist) == 14 and sum(hist) == 400
    assert (hist[0], hist[5], hist[10]) == (100, 200, 100)


def test_detour_doubles_the_path_ratio(make_script, config) -> None:
    # 3 m up, 4 m across, 3 m down: 10 m travelled for a 4 m straight line.
    s = make_script([[0.0, 0.0]], [[4.0, 0.0]])
    em = EpisodeMetrics(config, s.setup)
    legs = [([0.0, 0.5], 60), ([0.5, 0.0], 80), ([0.0, -0.5], 60)]
    for vel, steps in legs:
        for _ in range(steps):
            em.update(s.step(vel=[vel]))
    em.update(s.step(vel=[[0.0, 0.0]], arrived=[True]))
    out = em.summary()
    assert out["path_length_ratio"] == pytest.approx(10.0 / 4.0)
    assert out["success_rate"] == 1.0
    assert out["time_to_goal_s"] == pytest.approx(20.1)


def test_roaming_counts_every_goal_and_has_no_success_rate(make_script, config) -> None:
    s = make_script([[0.0, 0.0]], [[2.5, 0.0]], episodic=False)
    em = EpisodeMetrics(config, s.setup)
    for k in range(1, 101):
        if k == 50:  # the env hands out the next goal in the arrival step
            s.goals[0] = [2.5, 2.5]
        vel = [[0.5, 0.0]] if k <= 50 else [[0.0, 0.5]]
        em.update(s.step(vel=vel, arrived=[k in (50, 100)]))
    out = em.summary()
    assert out["success_rate"] is None
    assert out["goals_reached"] == 2
    assert out["goals_per_hour"] == pytest.approx(720.0)
    assert out["time_to_goal_s"] == pytest.approx(5.0)
    assert out["path_length_ratio"] == pytest.approx(1.0)


def test_episodic_counts_only_the_first_arrival(make_script, config) -> None:
    s = make_script([[0.0, 0.0]], [[1.0, 0.0]])
    em = EpisodeMetrics(config, s.setup)
    for k in range(1, 21):
        em.update(s.step(vel=[[0.5, 0.0]], arrived=[k in (10, 20)]))
    out = em.summary()
    assert (out["goals_reached"], out["success_rate"]) == (1, 1.0)


def test_deadlock_halt_and_stuck_time(make_script, config) -> None:
    s = make_script([[0.0, 0.0], [1.0, 0.0]], [[5.0, 0.0], [-4.0, 0.0]])
    em = EpisodeMetrics(config, s.setup)
    for _ in range(150):
        em.update(s.step())
    out = em.summary()
    assert (out["halts_multiple_overlapping"], out["deadlocks"], out["collisions"]) == (1, 1, 0)
    assert out["deadlock_time_s"] == pytest.approx(2 * 41 * 0.1)
    assert out["halt_time_s"] == pytest.approx(2 * 141 * 0.1)
    assert out["stuck_time_s"] == pytest.approx(30.0)
    assert out["stuck_time_per_robot_s"] == pytest.approx([15.0, 15.0])
    assert out["mean_speed_mps"] == 0.0 and out["min_moving_speed_mps"] is None


def test_inactive_robots_are_left_out(make_script, config) -> None:
    s = make_script([[0.0, 0.0], [0.5, 0.0]], [[5.0, 0.0], [5.0, 0.0]])
    s.active[1] = False
    em = EpisodeMetrics(config, s.setup)
    for _ in range(10):
        em.update(s.step(vel=[[0.3, 0.0], [0.7, 0.0]]))
    out = em.summary()
    assert out["max_speed_mps"] == 0.3
    assert out["min_separation_m"] is None
    assert sum(out["speed_histogram"]) == 10  # type: ignore[arg-type]


def test_speed_bin_is_configurable(make_script) -> None:
    s = make_script([[0.0, 0.0]], [[5.0, 0.0]])
    em = EpisodeMetrics(MonitorConfig(speed_bin_mps=0.1), s.setup)
    em.update(s.step(vel=[[0.75, 0.0]]))  # above the top speed: lands in the last bin
    assert em.summary()["speed_histogram"] == [0, 0, 0, 0, 0, 0, 1]


def test_pickled_metrics_continue_identically(make_script, config) -> None:
    s = make_script([[0.0, 0.0], [1.0, 0.0], [0.0, 3.0]], [[5.0, 0.0], [-4.0, 0.0], [4.0, 3.0]])
    em = EpisodeMetrics(config, s.setup)
    records = [
        s.step(vel=[[0, 0], [0, 0], [0.4 if k < 70 else 0.2, 0]], arrived=[False, False, k == 100])
        for k in range(1, 151)
    ]
    for r in records[:50]:
        em.update(r)
    clone = pickle.loads(pickle.dumps(em))
    for r in records[50:]:
        em.update(r)
        clone.update(r)
    assert clone.summary() == em.summary()
    assert em.summary()["goals_reached"] == 1 and em.summary()["mean_speed_mps"] > 0


def test_undefined_values_are_none_and_the_summary_is_json(make_script, config) -> None:
    import json

    s = make_script([[0.0, 0.0]], [[5.0, 0.0]])
    em = EpisodeMetrics(config, s.setup)
    for _ in range(3):
        em.update(s.step())
    out = em.summary()
    assert out["time_to_goal_s"] is None and out["path_length_ratio"] is None
    assert not any(isinstance(v, float) and math.isnan(v) for v in out.values())
    assert out == em.summary()  # no NaN: equal to itself
    json.dumps(out, allow_nan=False)
