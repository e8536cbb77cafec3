"""Episode logs: round trip, atomic writing, and offline recomputation equal to the online run."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from corca_env.config import MonitorConfig
from corca_env.data_types import StepRecord
from corca_env.metrics import (
    EpisodeLogWriter,
    EpisodeMetrics,
    read_log,
    recompute,
    write_log,
)


def busy_episode(make_script) -> tuple[object, list[StepRecord]]:
    """Robots 0 and 1 deadlock face to face; robots 2 and 3 halt in contact (a collision), then
    drive off, and robot 2 arrives."""
    s = make_script(
        [[0.0, 0.0], [1.0, 0.0], [0.0, 5.0], [0.8, 5.0]],
        [[5.0, 0.0], [-4.0, 0.0], [3.0, 5.0], [9.0, 5.0]],
    )
    records = []
    for k in range(1, 301):
        s.touching[2:] = 50 <= k < 60
        moving = [0.0, 0.0] if k < 100 else [0.3137, 0.0]
        records.append(
            s.step(
                vel=[[0, 0], [0, 0], moving, moving],
                turn=[0.0, 0.0, 0.0, 0.1],  # robot 3 turns, but too slowly to count as moving
                arrived=[False, False, k == 250, False],
                robot_contacts=int(k == 50),
            )
        )
    return s.setup, records


def same(a: dict, b: dict) -> bool:
    return json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)


@pytest.mark.parametrize("name", ["episode.jsonl", "episode.jsonl.gz"])
def test_offline_recompute_equals_online(tmp_path: Path, make_script, config, name) -> None:
    setup, records = busy_episode(make_script)
    online = EpisodeMetrics(config, setup)
    for r in records:
        online.update(r)
    path = tmp_path / "logs" / name
    write_log(path, setup, config, records)
    offline = recompute(path)
    assert same(offline, online.summary())
    assert offline["halts_multiple_overlapping"] == 2
    assert offline["deadlocks"] == 1 and offline["collisions"] == 1


def test_read_log_round_trips_records(tmp_path: Path, make_script, config) -> None:
    setup, records = busy_episode(make_script)
    custom = MonitorConfig(t_deadlock_s=5.0)
    write_log(tmp_path / "e.jsonl.gz", setup, custom, records)
    log = read_log(tmp_path / "e.jsonl.gz")
    assert log.config == custom and log.setup.episodic == setup.episodic
    np.testing.assert_array_equal(log.setup.starts_world, setup.starts_world)
    assert len(log.records) == len(records)
    for got, want in zip(log.records, records, strict=True):
        assert got.time_s == want.time_s and got.new_robot_contacts == want.new_robot_contacts
        np.testing.assert_array_equal(got.positions_world, want.positions_world)
        np.testing.assert_array_equal(got.touching, want.touching)
        np.testing.assert_array_equal(got.turn_rates_radps, want.turn_rates_radps)
        assert got.touching.dtype == bool


def test_recompute_with_other_thresholds(tmp_path: Path, make_script, config) -> None:
    setup, records = busy_episode(make_script)
    write_log(tmp_path / "e.jsonl", setup, config, records)
    base = recompute(tmp_path / "e.jsonl")
    quick = recompute(tmp_path / "e.jsonl", MonitorConfig(t_deadlock_s=2.0))
    assert quick["deadlock_time_s"] > base["deadlock_time_s"]


def test_nan_positions_survive(tmp_path: Path, make_script, config) -> None:
    s = make_script([[0.0, 0.0]], [[1.0, 0.0]])
    r = s.step()
    r.positions_world[0] = math.nan
    write_log(tmp_path / "e.jsonl", s.setup, config, [r])
    assert np.isnan(read_log(tmp_path / "e.jsonl").records[0].positions_world).all()


def test_failed_write_leaves_no_file_and_keeps_the_old_one(tmp_path: Path, make_script, config):
    setup, records = busy_episode(make_script)
    path = tmp_path / "e.jsonl"
    write_log(path, setup, config, records[:3])
    before = path.read_bytes()
    with pytest.raises(RuntimeError), EpisodeLogWriter(path, setup, config) as log:
        log.write(records[0])
        raise RuntimeError("crash mid-episode")
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["e.jsonl"]


def test_gzip_output_is_reproducible(tmp_path: Path, make_script, config) -> None:
    setup, records = busy_episode(make_script)
    write_log(tmp_path / "a.jsonl.gz", setup, config, records)
    write_log(tmp_path / "b.jsonl.gz", setup, config, records)
    assert (tmp_path / "a.jsonl.gz").read_bytes() == (tmp_path / "b.jsonl.gz").read_bytes()


def test_foreign_file_is_rejected(tmp_path: Path) -> None:
    path = tmp_path / "other.jsonl"
    path.write_text('{"format": "something else"}\n', encoding="utf-8")
    with pytest.raises(ValueError, match=r"not a corca_env\.episode_log"):
        recompute(path)
