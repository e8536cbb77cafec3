"""``finish_mode: hold``: arrived robots keep acting on their policy, counted as arrived once."""

from __future__ import annotations

import numpy as np
import pytest

import corca_env
from corca_env.config import ConfigError
from corca_env.policies.team import make_team, policy_seeds


def _first_arrival_then_forward(mode: str, steps: int = 20) -> tuple[float, int, float, bool]:
    """C-ORCA until a robot arrives, then that robot drives forward for ``steps``.

    Returns how far the arrived robot moved, its goals reached, the success rate and whether
    it still reads ``at_goal`` in its own observation.
    """
    env = corca_env.parallel_env("crossing", finish_mode=mode)
    env.reset(seed=3)
    team = make_team("corca")
    team.reset(dict(zip(env.agents, policy_seeds(3, len(env.agents)), strict=True)))
    arrived = -1
    while arrived < 0:
        step = env.step_array(team.act_batch(env.observation_batch()))
        if step.at_goal.any():
            arrived = int(np.flatnonzero(step.at_goal)[0])
    start = env.frame().poses[arrived, :2].copy()
    for _ in range(steps):
        actions = team.act_batch(env.observation_batch())
        actions[arrived] = [1.0, 0.0]  # full speed ahead, no turn
        step = env.step_array(actions)
    moved = float(np.hypot(*(env.frame().poses[arrived, :2] - start)))
    at_goal = bool(env.observation_batch().at_goal[arrived])
    reached = int(step.goals_reached[arrived])
    return moved, reached, float(env.episode_summary()["success_rate"]), at_goal


def test_park_freezes_an_arrived_robot_and_hold_lets_it_act() -> None:
    parked = _first_arrival_then_forward("park")
    held = _first_arrival_then_forward("hold")
    assert parked[0] < 0.1  # its commands are zeroed: it only brakes to a stop
    assert held[0] > 0.5  # under hold it drives on (2 s at up to 0.7 m/s)
    for _moved, reached, success, at_goal in (parked, held):
        assert reached == 1  # counted once, not again on leaving and returning
        assert success >= 1 / 8
        assert at_goal  # its own observation says it has arrived


def test_hold_is_deterministic_and_ends_when_every_robot_has_arrived() -> None:
    def run() -> tuple[int, dict]:
        env = corca_env.parallel_env("crossing", finish_mode="hold")
        env.reset(seed=1)
        team = make_team("corca")
        team.reset(dict(zip(env.agents, policy_seeds(1, len(env.agents)), strict=True)))
        steps = 0
        while env.agents:
            env.step_array(team.act_batch(env.observation_batch()))
            steps += 1
        return steps, env.episode_summary()

    first, second = run(), run()
    assert first == second
    assert first[1]["success_rate"] == 1.0
    assert first[0] < 60.0 / 0.1  # ended on the last arrival, before the time limit


def test_unknown_finish_mode_names_hold_among_the_choices() -> None:
    with pytest.raises(ConfigError, match=r"'park', 'hold', 'remove' or 'roam'"):
        corca_env.parallel_env("crossing", finish_mode="stay")
