"""Episode metrics: the deadlock monitor plus speed, goal, path, contact and separation statistics.

Definitions (all over the steps fed to :meth:`EpisodeMetrics.update`; a sample is one robot at one
step, each worth ``dt_s``):

* ``duration_s``: steps x ``dt_s``.
* ``halts_single``, ``halts_multiple_separate``, ``halts_multiple_overlapping``, ``deadlocks``,
  ``collisions``: the :class:`~corca_env.metrics.monitor.DeadlockMonitor` counts (definitions
  there).
* ``max_speed_mps`` / ``mean_speed_mps``: over all samples of active robots, halted and waiting
  ones included (the paper's "average velocity" over the whole run).
* ``min_moving_speed_mps``: lowest speed among samples at or above ``v_halt_mps`` (the paper's
  "minimum velocity other than halt"). With finite acceleration a robot crosses every speed when
  it starts or stops, so this is a lower bound; read the speed histogram for the typical floor.
* Goals: a robot *reaches a goal* when :attr:`StepRecord.arrived` is set. A *leg* runs from the
  episode start, or the robot's previous arrival, to its next arrival. Episodic runs count only
  each robot's first arrival; roaming counts them all. ``time_to_goal_s`` and
  ``path_length_ratio`` (distance travelled over the straight line from the leg's start to the
  goal pursued, i.e. the previous step's goal) are means over legs.
* ``success_rate``: episodic, fraction of robots that arrived; NaN for roaming (no fixed task),
  so that averages over episodes can use ``nanmean``. Means over no legs are NaN too.
* Contacts come from :attr:`StepRecord.new_robot_contacts` / ``new_wall_contacts``;
  ``contacts_per_hour`` is robot-robot plus robot-wall per hour of simulated time.
* ``min_separation_m``: smallest centre-to-centre distance of two active robots (NaN if fewer
  than two were ever active).
* ``halt_time_s``, ``deadlock_time_s``, ``stuck_time_s``: robot-seconds halted, flagged
  ``in_deadlock`` (from the moment it is recognized) and stuck; ``stuck_time_per_robot_s`` lists
  the stuck time of each robot.
* ``speed_histogram``: counts of active samples per ``speed_bin_mps`` bin from 0 to the fleet's
  top speed; the last bin also holds speeds above it.
"""

from __future__ import annotations

import math

import numpy as np

from corca_env.config import MonitorConfig
from corca_env.data_types import EpisodeSetup, StepRecord
from corca_env.metrics.monitor import DeadlockMonitor, MonitorFlags

SummaryValue = float | int | list[float] | list[int]
"""A summary entry: a scalar, or a list (histogram, per-robot values)."""


def _mean(values: list[float]) -> float:
    return float(np.mean(values)) if values else math.nan


class EpisodeMetrics:
    """Accumulates every episode metric from one :class:`StepRecord` per step.

    The env calls :meth:`update` after each step and puts the returned flags in its infos; an
    offline replay of a log calls the same method, so both give identical numbers.
    """

    def __init__(self, config: MonitorConfig, setup: EpisodeSetup) -> None:
        self.config = config
        self.setup = setup
        self.monitor = DeadlockMonitor(config, setup)
        n = len(setup.radii_m)
        top = float(np.max(setup.max_speeds_mps)) if n else 0.0
        self._bins = max(1, math.ceil(top / config.speed_bin_mps - 1e-9))
        self._histogram = np.zeros(self._bins, dtype=np.int64)
        self._steps = 0
        self._samples = 0
        self._speed_sum = 0.0
        self._max_speed = 0.0
        self._min_moving = math.inf
        self._min_sep_sq = math.inf
        self._robot_contacts = 0
        self._wall_contacts = 0
        self._halted_samples = 0
        self._deadlock_samples = 0
        self._stuck_samples = np.zeros(n, dtype=np.int64)
        self._prev_pos = np.array(setup.starts_world, dtype=float)
        self._prev_goals: np.ndarray | None = None
        self._path = np.zeros(n)
        self._leg_start_pos = self._prev_pos.copy()
        self._leg_start_time = np.full(n, math.nan)
        self._ever_arrived = np.zeros(n, dtype=bool)
        self._leg_times: list[float] = []
        self._leg_ratios: list[float] = []

    def update(self, record: StepRecord) -> MonitorFlags:
        """Fold one step into the metrics and return the monitor's per-robot flags."""
        if self._steps == 0:
            self._leg_start_time[:] = record.time_s - self.setup.dt_s
        self._steps += 1
        vel, pos, active = record.velocities_world, record.positions_world, record.active
        speeds = np.hypot(vel[:, 0], vel[:, 1])
        flags = self.monitor.update(record, speeds)
        everyone = bool(active.all())
        self._speed_stats(speeds if everyone else speeds[active])
        self._min_sep_sq = min(self._min_sep_sq, self._min_separation_sq(pos, active))
        self._robot_contacts += record.new_robot_contacts
        self._wall_contacts += record.new_wall_contacts
        self._halted_samples += int(np.count_nonzero(flags.halted))
        self._deadlock_samples += int(np.count_nonzero(flags.in_deadlock))
        self._stuck_samples += flags.stuck
        step = np.hypot(pos[:, 0] - self._prev_pos[:, 0], pos[:, 1] - self._prev_pos[:, 1])
        if everyone:
            self._path += step
            self._prev_pos = pos.copy()
        else:
            self._path += np.where(active, step, 0.0)
            self._prev_pos = np.where(active[:, None], pos, self._prev_pos)
        if record.arrived.any():
            pursued = record.goals_world if self._prev_goals is None else self._prev_goals
            self._close_legs(record, pursued)
        self._prev_goals = record.goals_world.copy()
        return flags

    def _speed_stats(self, speeds: np.ndarray) -> None:
        """Fold the speeds of this step's active robots into sums, extremes and the histogram."""
        if not speeds.size:
            return
        self._samples += speeds.size
        self._speed_sum += float(speeds.sum())
        self._max_speed = max(self._max_speed, float(speeds.max()))
        self._min_moving = min(
            self._min_moving,
            float(np.min(speeds, where=speeds >= self.config.v_halt_mps, initial=math.inf)),
        )
        bins = np.minimum((speeds / self.config.speed_bin_mps).astype(np.int64), self._bins - 1)
        self._histogram += np.bincount(bins, minlength=self._bins)

    @staticmethod
    def _min_separation_sq(pos: np.ndarray, active: np.ndarray) -> float:
        """Smallest squared centre distance between two active robots (inf if fewer than two).

        The closest pair is found from the Gram matrix (one BLAS call, fast for large fleets) and
        its distance is then recomputed exactly from the two positions.
        """
        p = pos if active.all() else pos[active]
        if len(p) < 2:
            return math.inf
        sq = np.einsum("ij,ij->i", p, p)
        gram = sq[:, None] + sq[None, :] - 2.0 * (p @ p.T)
        gram.flat[:: len(p) + 1] = math.inf
        i, j = divmod(int(gram.argmin()), len(p))
        delta = p[i] - p[j]
        return float(delta @ delta)

    def _close_legs(self, record: StepRecord, pursued: np.ndarray) -> None:
        """Record the legs that end with an arrival at this step and start new ones."""
        arrived = record.arrived & ~self._ever_arrived if self.setup.episodic else record.arrived
        for i in np.flatnonzero(arrived):
            self._leg_times.append(record.time_s - float(self._leg_start_time[i]))
            straight = float(np.hypot(*(pursued[i] - self._leg_start_pos[i])))
            if straight > 0.0:
                self._leg_ratios.append(float(self._path[i]) / straight)
        self._ever_arrived |= record.arrived
        self._leg_start_time[arrived] = record.time_s
        self._leg_start_pos[arrived] = record.positions_world[arrived]
        self._path[arrived] = 0.0

    def summary(self) -> dict[str, SummaryValue]:
        """All episode metrics as plain Python numbers (keys in the module docstring)."""
        mon, dt = self.monitor, self.setup.dt_s
        duration = self._steps * dt
        hours = duration / 3600.0
        contacts = self._robot_contacts + self._wall_contacts
        n = len(self.setup.radii_m)
        goals = len(self._leg_times)
        return {
            "duration_s": duration,
            "max_speed_mps": self._max_speed,
            "min_moving_speed_mps": self._min_moving if self._min_moving < math.inf else math.nan,
            "mean_speed_mps": self._speed_sum / self._samples if self._samples else math.nan,
            "halts_single": mon.halts_single,
            "halts_multiple_separate": mon.halts_multiple_separate,
            "halts_multiple_overlapping": mon.halts_multiple_overlapping,
            "deadlocks": mon.deadlocks,
            "collisions": mon.collisions,
            "success_rate": goals / n if self.setup.episodic and n else math.nan,
            "time_to_goal_s": _mean(self._leg_times),
            "goals_reached": goals,
            "goals_per_hour": goals / hours if hours else math.nan,
            "path_length_ratio": _mean(self._leg_ratios),
            "robot_contacts": self._robot_contacts,
            "wall_contacts": self._wall_contacts,
            "contacts_per_hour": contacts / hours if hours else math.nan,
            "min_separation_m": math.sqrt(self._min_sep_sq)
            if self._min_sep_sq < math.inf
            else math.nan,
            "halt_time_s": self._halted_samples * dt,
            "deadlock_time_s": self._deadlock_samples * dt,
            "stuck_time_s": int(self._stuck_samples.sum()) * dt,
            "stuck_time_per_robot_s": [int(k) * dt for k in self._stuck_samples],
            "speed_histogram": [int(k) for k in self._histogram],
        }
