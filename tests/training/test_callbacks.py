"""Rates logged by the periodic evaluation: totals over the summed simulated time."""

import math

import pytest

from corca_env.training.callbacks import fleet_rates


def _episode(duration_s: float, success: float | None, **counts: int) -> dict[str, float | None]:
    base = {"robot_contacts": 0, "wall_contacts": 0, "collisions": 0, "deadlocks": 0, "stalls": 0,
            "group_stalls": 0}  # fmt: skip
    return {"duration_s": duration_s, "success_rate": success, "mean_speed_mps": 0.3,
            **base, **counts}  # fmt: skip


def test_rates_weigh_episodes_by_their_simulated_time() -> None:
    rates = fleet_rates([
        _episode(3600.0, 1.0, robot_contacts=2, wall_contacts=1, stalls=4),
        _episode(1800.0, 0.5, deadlocks=3, collisions=1, stalls=2, group_stalls=1),
    ])  # fmt: skip
    assert rates["success_rate"] == pytest.approx(0.75)
    assert rates["contacts_per_hour"] == pytest.approx(3 / 1.5)
    assert rates["deadlocks_per_hour"] == pytest.approx(3 / 1.5)
    assert rates["collisions_per_hour"] == pytest.approx(1 / 1.5)
    assert rates["stalls_per_hour"] == pytest.approx(6 / 1.5)
    assert rates["group_stalls_per_hour"] == pytest.approx(1 / 1.5)


def test_roaming_episodes_have_no_success_rate() -> None:
    # summaries say None where a value is undefined (roaming has no success rate)
    assert math.isnan(fleet_rates([_episode(60.0, None)])["success_rate"])
