"""The compiled scoring reproduces the earlier per-robot Python loop exactly.

The expected totals below were produced by the Python implementation this one replaced, on the
same seeded synthetic steps (estimates near true robots, ghosts, duplicates that tie, inactive
robots, walls that block line of sight).
"""

from __future__ import annotations

import numpy as np

from corca_env.config import RobotConfig, SonarConfig
from corca_env.physics.robot import footprint_corners
from corca_env.sensors.estimation_quality import (
    FOUND,
    FOUND_ALL,
    GHOSTS,
    NEAR,
    NEAR_ALL,
    ROBOT_STEPS,
    EstimationQuality,
    first_returns,
)
from corca_env.sensors.sonar import ray_pattern

WALLS = np.array([[[-1, -3], [-1, 3]], [[2, -2], [2, 4]], [[-4, 1], [4, 1.2]]], dtype=float)


def _synthetic_steps(steps: int = 400, n: int = 8) -> list[tuple[np.ndarray, ...]]:
    rng = np.random.default_rng(1)
    out = []
    for _ in range(steps):
        pos = rng.uniform(-4, 4, (n, 2))
        vel = rng.normal(0, 0.4, (n, 2))
        active = rng.random(n) > 0.1
        table = np.zeros((n, 12, 5))
        counts = np.zeros(n, dtype=np.int64)
        for i in range(n):
            rows = []
            for j in range(n):
                if j != i and rng.random() < 0.6:
                    rel = pos[j] - pos[i] + rng.normal(0, 0.2, 2)
                    rows.append(np.r_[rel, vel[j] + rng.normal(0, 0.1, 2), 0.5])
            for _ in range(rng.integers(0, 3)):
                rows.append(np.r_[rng.uniform(-3, 3, 2), rng.normal(0, 0.3, 2), 0.5])
            if rng.random() < 0.05 and rows:  # a duplicate estimate: ties in the matching
                rows.append(rows[0].copy())
            counts[i] = len(rows)
            if rows:
                table[i, : len(rows)] = rows
        out.append((pos, vel, active, table[:, : max(counts.max(), 1)].copy(), counts))
    return out


def test_compiled_scoring_matches_the_python_loop_it_replaced() -> None:
    quality = EstimationQuality(WALLS)
    for step in _synthetic_steps():
        quality.update(*step)
    c = quality.counters
    assert (c[GHOSTS], c[ROBOT_STEPS], c[NEAR], c[NEAR_ALL], c[FOUND], c[FOUND_ALL]) == (
        4629, 2856, 2476, 3978, 1461, 2331,
    )  # fmt: skip
    pos, vel = quality.matched_errors
    assert len(pos) == 10385
    assert float(pos.sum()) == 2444.0296053860543
    assert float(vel.sum()) == 1448.121237753966
    assert quality.summary() == {
        "recall_2p5m": 0.590064620355412,
        "recall_2p5m_all": 0.5859728506787331,
        "position_error_median_m": 0.22806565259611877,
        "position_error_p90_m": 0.3972612243430387,
        "velocity_error_median_mps": 0.11991891208351374,
        "velocity_error_p90_mps": 0.22480752167685267,
        "ghosts_per_robot_step": 1.620798319327731,
    }


def test_greedy_matching_takes_the_nearest_pair_first() -> None:
    # estimate 0 is 0.3 m from robot 1 and 0.1 m from robot 2; estimate 1 is 0.2 m from robot 1
    positions = np.array([[0.0, 0.0], [2.0, 0.0], [2.4, 0.0]])
    table = np.zeros((3, 2, 5))
    table[0, 0, :2] = [2.3, 0.0]
    table[0, 1, :2] = [1.8, 0.0]
    quality = EstimationQuality()
    quality.update(positions, np.zeros((3, 2)), np.ones(3, bool), table, np.array([2, 0, 0]))
    np.testing.assert_allclose(np.sort(quality.matched_errors[0]), [0.1, 0.2])
    assert quality.counters[GHOSTS] == 0


def test_a_wall_between_the_centres_takes_a_neighbour_out_of_recall_only() -> None:
    positions = np.array([[0.0, 0.0], [1.0, 0.0]])
    walls = np.array([[[0.5, -1.0], [0.5, 1.0]]])
    quality = EstimationQuality(walls)
    quality.update(positions, np.zeros((2, 2)), np.ones(2, bool), np.zeros((2, 1, 5)), np.zeros(2))
    summary = quality.summary()
    assert summary["recall_2p5m_all"] == 0.0
    assert summary["recall_2p5m"] != summary["recall_2p5m"]  # none in sight: undefined (NaN)


def test_visible_recall_leaves_out_a_robot_hidden_behind_another() -> None:
    mounts, angles = ray_pattern(SonarConfig())
    rays = np.column_stack((mounts, angles))
    corners = footprint_corners(RobotConfig())
    poses = np.array([[0.0, 0.0, 0.0], [1.5, 0.0, 0.0], [2.4, 0.0, 0.0]])  # 2 behind 1
    seen = first_returns(poses, rays, 1, np.zeros((0, 4)), corners)
    assert seen[0, 1] and not seen[0, 2] and not seen.diagonal().any()
    table = np.zeros((3, 1, 5))
    table[0, 0, :2] = [1.5, 0.0]  # robot 0 reports robot 1 only; the others report nothing
    quality = EstimationQuality()
    quality.update(
        poses[:, :2], np.zeros((3, 2)), np.ones(3, bool), table, np.array([1, 0, 0]), seen
    )
    summary = quality.summary()
    visible_pairs = int(seen.sum())  # every pair is within 2.5 m here
    assert summary["recall_2p5m"] == 1 / 6
    assert summary["recall_2p5m_visible"] == 1 / visible_pairs
    assert summary["recall_2p5m_seen_1s"] == 1 / visible_pairs  # the first step: seen = visible
    assert "recall_2p5m_visible" not in EstimationQuality().summary()
