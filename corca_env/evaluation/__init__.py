"""Evaluation of any policy, rule-based or learned, on the same metrics: rollouts and reports."""

from corca_env.evaluation.experiment import Experiment, PolicySpec, QuickSettings
from corca_env.evaluation.rollout import EpisodeTask, run_episode
from corca_env.evaluation.runner import evaluate
from corca_env.evaluation.video import render_episode

__all__ = [
    "EpisodeTask",
    "Experiment",
    "PolicySpec",
    "QuickSettings",
    "evaluate",
    "render_episode",
    "run_episode",
]
