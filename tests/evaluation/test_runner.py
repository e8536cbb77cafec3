import json
from pathlib import Path

import pytest

from corca_env.config import ConfigError
from corca_env.evaluation import Experiment, PolicySpec, evaluate

EXPERIMENT = Experiment(
    name="tiny",
    scenario="crossing",
    policies=(PolicySpec("orca", label="ORCA"), PolicySpec("goal_seek")),
    episodes=3,
    duration_s=8.0,
    video_s=0.0,
)


def _episodes(out: Path) -> list[dict]:
    rows = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
    for row in rows:
        row.pop("wall_time_s")
    return rows


def test_results_do_not_depend_on_worker_count(tmp_path: Path) -> None:
    evaluate(EXPERIMENT, tmp_path / "one", workers=1, plots_on=False, video=False)
    evaluate(EXPERIMENT, tmp_path / "two", workers=2, plots_on=False, video=False)
    assert _episodes(tmp_path / "one") == _episodes(tmp_path / "two")


def test_interrupted_run_resumes_only_missing_episodes(tmp_path: Path) -> None:
    out = tmp_path / "run"
    first = evaluate(EXPERIMENT, out, plots_on=False, video=False)
    missing = out / "episodes" / "goal_seek" / "00001.json"
    kept = out / "episodes" / "ORCA" / "00000.json"
    kept_before = kept.read_text()
    missing.unlink()
    second = evaluate(EXPERIMENT, out, plots_on=False, video=False)
    assert missing.exists() and kept.read_text() == kept_before
    for policy in first:
        assert first[policy]["deadlocks"] == second[policy]["deadlocks"]
        assert first[policy]["mean_speed_mps"] == second[policy]["mean_speed_mps"]


def test_a_folder_of_another_experiment_is_refused(tmp_path: Path) -> None:
    evaluate(EXPERIMENT, tmp_path, plots_on=False, video=False)
    other = Experiment(
        scenario="doorway", policies=(PolicySpec("goal_seek"),), episodes=1, duration_s=5.0
    )
    with pytest.raises(ConfigError, match="different experiment"):
        evaluate(other, tmp_path, plots_on=False, video=False)


def test_experiment_files_are_strict(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text("scenario: roaming\nepisods: 3\n")
    with pytest.raises(ConfigError, match="did you mean 'episodes'"):
        Experiment.from_yaml(path)


def test_adding_a_policy_reuses_the_finished_episodes(tmp_path: Path) -> None:
    first = Experiment(
        scenario="crossing",
        policies=(PolicySpec("goal_seek"),),
        episodes=2,
        duration_s=5.0,
        video_s=0.0,
    )
    evaluate(first, tmp_path, plots_on=False, video=False)
    kept = (tmp_path / "episodes" / "goal_seek" / "00000.json").read_text()
    more = Experiment(
        scenario="crossing",
        policies=(PolicySpec("goal_seek"), PolicySpec("random")),
        episodes=2,
        duration_s=5.0,
        video_s=0.0,
    )
    summary = evaluate(more, tmp_path, plots_on=False, video=False)
    assert set(summary) == {"goal_seek", "random"}
    assert (tmp_path / "episodes" / "goal_seek" / "00000.json").read_text() == kept
    changed = Experiment(
        scenario="crossing",
        policies=(PolicySpec("goal_seek", params={"slowdown_dist_m": 0.5}),),
        episodes=2,
        duration_s=5.0,
        video_s=0.0,
    )
    with pytest.raises(ConfigError, match="policy goal_seek"):
        evaluate(changed, tmp_path, plots_on=False, video=False)
