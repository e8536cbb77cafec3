from pathlib import Path

import pytest

from corca_env.evaluation.rollout import EpisodeTask, run_episode
from corca_env.metrics import recompute


@pytest.mark.parametrize(("scenario", "policy"), [("crossing", "goal_seek"), ("roaming", "orca")])
def test_offline_recomputation_equals_the_online_summary(
    tmp_path: Path, scenario: str, policy: str
) -> None:
    log = tmp_path / "episode.jsonl.gz"
    task = EpisodeTask(
        scenario, policy, {}, policy, 0, 5, env={"duration_s": 40.0}, log_path=str(log)
    )
    online = run_episode(task)
    offline = recompute(log)
    for key, value in offline.items():
        assert online[key] == value or (value != value and online[key] != online[key]), key
