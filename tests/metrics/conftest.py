"""Hand-made trajectories for the metrics tests: a scripted world stepped by the test."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from corca_env.config import MonitorConfig, RobotConfig
from corca_env.data_types import EpisodeSetup, StepRecord

RADIUS = RobotConfig().radius_m
DT = 0.1


class Script:
    """A kinematic world: each step moves robots by velocity * dt and emits a StepRecord.

    Turn rates only enter the record (headings are not tracked): the monitor reads them directly.
    """

    def __init__(
        self, positions: list[list[float]], goals: list[list[float]], episodic: bool = True
    ) -> None:
        self.pos = np.array(positions, dtype=float)
        n = len(self.pos)
        self.goals = np.array(goals, dtype=float)
        self.vel = np.zeros((n, 2))
        self.turn = np.zeros(n)
        self.at_goal = np.zeros(n, dtype=bool)
        self.active = np.ones(n, dtype=bool)
        self.touching = np.zeros(n, dtype=bool)
        self.steps = 0
        self.setup = EpisodeSetup(
            dt_s=DT,
            radii_m=np.full(n, RADIUS),
            max_speeds_mps=np.full(n, 0.7),
            starts_world=self.pos.copy(),
            episodic=episodic,
        )

    def step(
        self,
        vel: list[list[float]] | None = None,
        turn: list[float] | None = None,
        arrived: list[bool] | None = None,
        robot_contacts: int = 0,
        wall_contacts: int = 0,
    ) -> StepRecord:
        if vel is not None:
            self.vel = np.array(vel, dtype=float)
        if turn is not None:
            self.turn = np.array(turn, dtype=float)
        self.steps += 1
        self.pos = self.pos + self.vel * DT
        n = len(self.pos)
        return StepRecord(
            time_s=self.steps * DT,
            positions_world=self.pos.copy(),
            velocities_world=self.vel.copy(),
            turn_rates_radps=self.turn.copy(),
            goals_world=self.goals.copy(),
            at_goal=self.at_goal.copy(),
            active=self.active.copy(),
            arrived=np.zeros(n, dtype=bool) if arrived is None else np.array(arrived),
            touching=self.touching.copy(),
            new_robot_contacts=robot_contacts,
            new_wall_contacts=wall_contacts,
        )


@pytest.fixture
def make_script() -> Callable[..., Script]:
    return Script


@pytest.fixture
def config() -> MonitorConfig:
    return MonitorConfig()
