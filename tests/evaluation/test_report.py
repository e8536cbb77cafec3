import math

import pytest

from corca_env.evaluation.plots import halt_counts_figure, halt_counts_png
from corca_env.evaluation.report import (
    NOT_COMPARABLE,
    aggregate,
    identical_episodes,
    mean_ci95,
    t_quantile_975,
    table_markdown,
)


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
        "stalls": 0, "stall_time_s": 0.0, "group_stalls": 0, "group_stall_time_s": 0.0,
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


def test_equal_values_have_an_exact_zero_interval() -> None:
    assert mean_ci95([0.7] * 120) == (0.7, 0.0)
    assert mean_ci95([0.1, 0.2, 0.3, None])[1] > 0


def test_undefined_values_as_none_are_left_out() -> None:
    agg = aggregate(
        [
            _episode(time_to_goal_s=None, path_length_ratio=None),
            _episode(time_to_goal_s=4.0, path_length_ratio=None),
        ]
    )
    assert agg["time_to_goal_s"] == 4.0 and agg["time_to_goal_s_episode_mean"] == 4.0
    assert math.isnan(agg["path_length_ratio"])
    roaming = aggregate([_episode(success_rate=None), _episode(success_rate=None)])
    assert "| Success rate | n/a | n/a |" in table_markdown({"orca": roaming}, "t")


def _policies(episodes: int, seconds: float) -> dict:
    eps = [_episode(duration_s=seconds, halts_single=k) for k in range(episodes)]
    return {"ORCA": aggregate(eps), "C-ORCA": aggregate(eps), "goal_seek": aggregate(eps)}


def test_paper_columns_only_for_the_paper_protocol() -> None:
    summary = _policies(120, 3600.0)
    assert "(paper" not in table_markdown(summary, "crossing")
    full = table_markdown(summary, "roaming", paper=True)
    assert "| ORCA (paper) |" in full and "| C-ORCA (paper) |" in full
    assert "goal_seek (paper" not in full and "not comparable" not in full
    assert "| 252 | " in full  # the paper's overlapping halts of ORCA
    quick = table_markdown(_policies(2, 60.0), "roaming", paper=True)
    assert "ORCA (paper, not comparable)" in quick and "| ORCA (paper) |" not in quick
    assert NOT_COMPARABLE in quick


def test_a_symmetric_scenario_gets_a_notice_instead_of_intervals() -> None:
    same = aggregate([_episode(seed=k, wall_time_s=k + 1.0) for k in range(3)])
    assert same["identical_episodes"]
    table = table_markdown({"orca": same}, "antipodal")
    assert "±" not in table.split("Simulations:")[0]  # no "0.7 ± 0" rows
    assert "all 3 episodes are one and the same case" in table
    spread = aggregate([_episode(mean_speed_mps=0.5), _episode(mean_speed_mps=0.4)])
    assert not spread["identical_episodes"]
    rows = table_markdown({"orca": spread}, "t").split("Simulations:")[0]
    assert "| 0.45 ± 0.635 |" in rows
    assert "| 0.7 | 0.7 ± 0 |" in rows  # max speed: equal, so exactly 0
    noise = aggregate([_episode(max_speed_mps=0.7), _episode(max_speed_mps=0.7 + 2e-16)])
    assert "| 0.7 ± 0 |" in table_markdown({"orca": noise}, "t")  # rounding noise is no spread
    assert not identical_episodes([_episode()])


def test_halts_figure_says_no_halts_when_all_counts_are_zero() -> None:
    zero = aggregate([_episode(halts_single=0)])
    fig = halt_counts_figure({"orca": zero, "corca": zero})
    texts = [t.get_text() for ax in fig.axes for t in ax.texts]
    assert any("no halts" in t for t in texts)
    assert not any(ax.patches for ax in fig.axes)
    some = halt_counts_figure({"orca": aggregate([_episode(halts_single=2)])})
    assert not any("no halts" in t.get_text() for ax in some.axes for t in ax.texts)
    assert len(some.axes[0].patches) == 5
    assert halt_counts_png({"orca": zero})[:4] == b"\x89PNG"
