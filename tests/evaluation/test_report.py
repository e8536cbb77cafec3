import math

import pytest

from corca_env.evaluation.report import aggregate, mean_ci95, t_quantile_975


@pytest.mark.parametrize(
    ("dof", "expected"), [(2, 4.303), (4, 2.776), (9, 2.262), (30, 2.042), (119, 1.980)]
)
def test_t_quantile_matches_tables(dof: int, expected: float) -> None:
    assert t_quantile_975(dof) == pytest.approx(expected, abs=0.02 if dof == 2 else 0.002)


def test_mean_ci95_of_known_values() -> None:
    mean, half = mean_ci95([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0])
    assert mean == 5.5
    assert half == pytest.approx(2.262 * math.sqrt(55 / 6) / math.sqrt(10), rel=1e-3)
    assert math.isnan(mean_ci95([float("nan")])[0])


def _episode(**values: float) -> dict:
    base = {
        "duration_s": 60.0, "wall_time_s": 1.0, "speed_histogram": [1, 2],
        "max_speed_mps": 0.7, "min_moving_speed_mps": 0.2, "mean_speed_mps": 0.5,
        "halts_single": 1, "halts_multiple_separate": 0, "halts_multiple_overlapping": 0,
        "deadlocks": 0, "collisions": 0, "success_rate": 1.0, "time_to_goal_s": 10.0,
        "goals_reached": 8, "goals_per_hour": 480.0, "path_length_ratio": 1.1,
        "robot_contacts": 0, "wall_contacts": 0, "contacts_per_hour": 0.0,
        "min_separation_m": 1.0, "halt_time_s": 0.0, "deadlock_time_s": 0.0, "stuck_time_s": 0.0,
        "stalls": 0, "stall_time_s": 0.0,
    }  # fmt: skip
    return base | values


def test_aggregate_sums_counts_and_takes_extremes_like_the_paper() -> None:
    agg = aggregate(
        [_episode(halts_single=3, max_speed_mps=0.6), _episode(deadlocks=2, min_separation_m=0.8)]
    )
    assert agg["simulations"] == 2 and agg["total_time_s"] == 120.0
    assert agg["halts_single"] == 4 and agg["deadlocks"] == 2
    assert agg["max_speed_mps"] == 0.7 and agg["min_separation_m"] == 0.8
    assert agg["halts_single_episode_mean"] == 2.0
    assert agg["speed_histogram"] == [2, 4]
