"""Every experiment YAML shipped in ``configs/experiments`` loads, and so does each sweep point.

The docs quote these files' commands; a field renamed in the code must fail here, not for the
user who copies the command.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from corca_env.evaluation import Experiment
from corca_env.policies.team import make_team

EXPERIMENTS = sorted(
    (Path(__file__).resolve().parents[2] / "configs" / "experiments").glob("*.yaml")
)


def test_the_experiments_folder_is_not_empty() -> None:
    assert len(EXPERIMENTS) >= 5


@pytest.mark.parametrize("path", EXPERIMENTS, ids=lambda p: p.name)
def test_a_shipped_experiment_and_its_sweep_points_validate(path: Path) -> None:
    experiment = Experiment.from_yaml(path)
    points = experiment.points() if experiment.sweep else [({}, experiment)]
    assert points
    for _, point in points:
        for spec in point.policies:  # each team builds with its parameters, as the runner does
            make_team(spec.name, **spec.params)
