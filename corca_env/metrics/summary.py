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
* ``success_rate``: episodic, fraction of robots that arrived; ``None`` for roaming (no fixed
  task). Means over no legs are ``None`` too.
* Contacts come from :attr:`StepRecord.new_robot_contacts` / ``new_wall_contacts``;
  ``contacts_per_hour`` is robot-robot plus robot-wall per hour of simulated time.
* ``min_separation_m``: smallest centre-to-centre distance of two active robots (``None`` if
  fewer than two were ever active), the root of the exact float64 ``dx * dx + dy * dy`` of the
  closest pair, the same on every machine.
* ``halt_time_s``, ``deadlock_time_s``, ``stuck_time_s``: robot-seconds halted, flagged
  ``in_deadlock`` (from the moment it is recognized; collision clusters never are) and stuck,
  from the monitor's tallies; ``stuck_time_per_robot_s`` lists the stuck time of each robot.
* ``stalls``, ``stall_time_s``: the monitor's stalls (a robot ``t_deadlock_s`` without
  ``progress_eps_m`` of progress, halted or not) and robot-seconds flagged ``stalled``.
* ``group_stalls``, ``group_stall_time_s``: formations of groups of two or more stalled robots
  with overlapping zones (:mod:`corca_env.metrics.group_stall`) and robot-seconds in one.
* ``speed_histogram``: counts of active samples per ``speed_bin_mps`` bin from 0 to the fleet's
  top speed; the last bin also holds speeds above it.

Undefined values are ``None``, never NaN: NaN is not valid JSON and ``nan != nan`` breaks equality
of summaries (PettingZoo's ``parallel_seed_test`` compares the last step's infos). Aggregators
over episodes skip ``None`` (:func:`corca_env.evaluation.report.mean_ci95` and ``_combine``).

Implementation: :meth:`EpisodeMetrics.update` costs one monitor kernel and one kernel here (numba,
preallocated state, no Python loop over robots); the speed sum reproduces numpy's pairwise order,
so the numbers equal those of the plain numpy formulas. The closest pair is found by sort and
sweep against the running minimum, about O(N) per step for a fleet that keeps its distance.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from corca_env.config import MonitorConfig
from corca_env.data_types import EpisodeSetup, StepRecord
from corca_env.metrics.group_stall import GroupStallMonitor
from corca_env.metrics.monitor import DeadlockMonitor, MonitorFlags

SummaryValue = float | int | None | list[float] | list[int]
"""A summary entry: a scalar, ``None`` where undefined, or a list (histogram, per-robot values)."""

# Rows of EpisodeMetrics' per-robot float state, shape (6, N).
_PREV_X, _PREV_Y, _PREV_GX, _PREV_GY, _PATH, _SCRATCH = range(6)
# Entries of its float totals.
_SPEED_SUM, _MAX_SPEED, _MIN_MOVING, _MIN_SEP_SQ = range(4)


def _mean(values: list[float]) -> float | None:
    return float(np.mean(values)) if values else None


@njit("float64(float64[::1], int64, int64)", cache=True)
def _pairwise_sum(a: np.ndarray, lo: int, n: int) -> float:
    """``a[lo:lo + n].sum()`` in numpy's own order (pairwise, 8-way unrolled), bit for bit.

    The signature is fixed: a recursive numba function must not be specialized twice.
    """
    if n < 8:
        res = 0.0
        for i in range(lo, lo + n):
            res += a[i]
        return res
    if n <= 128:
        r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
        r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
        i = lo + 8
        end = lo + n - n % 8
        while i < end:
            r0, r1, r2, r3 = r0 + a[i], r1 + a[i + 1], r2 + a[i + 2], r3 + a[i + 3]
            r4, r5, r6, r7 = r4 + a[i + 4], r5 + a[i + 5], r6 + a[i + 6], r7 + a[i + 7]
            i += 8
        res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
        while i < lo + n:
            res += a[i]
            i += 1
        return res
    half = n // 2
    half -= half % 8
    return _pairwise_sum(a, lo, half) + _pairwise_sum(a, lo + half, n - half)


@njit(cache=True)
def _closest_pair_sq(pos: np.ndarray, active: np.ndarray, order: np.ndarray, best: float) -> float:
    """``min(best, smallest squared distance between two active robots)``, exactly.

    Sort and sweep: ``order`` (all robot indices, kept between steps) is re-sorted by x with an
    insertion sort, nearly free because robots barely move in a step; then each robot is paired
    only with the robots to its right that are less than ``sqrt(best)`` away in x. Starting from
    the episode's running minimum prunes almost every pair, and a pair's value is the same
    ``dx * dx + dy * dy`` as a full double loop would give.
    """
    n = pos.shape[0]
    k = 0
    for a in range(n):  # active robots with a finite x first, keeping their previous order
        i = order[a]
        if active[i] and math.isfinite(pos[i, 0]):
            order[a], order[k] = order[k], i
            k += 1
    for a in range(1, k):
        i = order[a]
        x = pos[i, 0]
        b = a
        while b > 0 and pos[order[b - 1], 0] > x:
            order[b] = order[b - 1]
            b -= 1
        order[b] = i
    for a in range(k):
        i = order[a]
        x, y = pos[i, 0], pos[i, 1]
        for b in range(a + 1, k):
            j = order[b]
            dx = pos[j, 0] - x
            dxx = dx * dx
            if dxx >= best:  # and so for every robot further right
                break
            dy = pos[j, 1] - y
            d = dxx + dy * dy
            if d < best:
                best = d
    return best


@njit(cache=True)
def _fold(
    step: tuple[np.ndarray, ...],
    state: tuple[np.ndarray, ...],
    v_halt: float,
    bin_width: float,
) -> int:
    """Fold one step's speeds, separation and paths into the totals; return the arrivals.

    ``step`` is ``(speeds, positions, goals, active, arrived)``, ``state`` the accumulators
    ``(track, order, totals, samples, histogram)``, both plain tuples (numba reads those in C, a
    named tuple in Python). Without arrivals the step's goals are also stored as the next step's
    "goals pursued".
    """
    speeds, pos, goals, active, arrived = step
    track, order, totals, samples, histogram = state
    n = pos.shape[0]
    scratch = track[_SCRATCH]
    k = 0
    for i in range(n):  # the speeds of the active robots, in order
        if active[i]:
            scratch[k] = speeds[i]
            k += 1
    if k:
        samples[0] += k
        totals[_SPEED_SUM] += _pairwise_sum(scratch, 0, k)
        last_bin = histogram.size - 1
        for a in range(k):
            speed = scratch[a]
            totals[_MAX_SPEED] = max(totals[_MAX_SPEED], speed)
            if speed >= v_halt:
                totals[_MIN_MOVING] = min(totals[_MIN_MOVING], speed)
            scaled = speed / bin_width  # compared first: casting NaN or inf is undefined
            histogram[int(scaled) if scaled < last_bin else last_bin] += 1
    totals[_MIN_SEP_SQ] = _closest_pair_sq(pos, active, order, totals[_MIN_SEP_SQ])
    arrivals = 0
    for i in range(n):
        if active[i]:
            dx, dy = pos[i, 0] - track[_PREV_X, i], pos[i, 1] - track[_PREV_Y, i]
            track[_PATH, i] += math.hypot(dx, dy)
            track[_PREV_X, i], track[_PREV_Y, i] = pos[i, 0], pos[i, 1]
        arrivals += arrived[i]
    if not arrivals:
        for i in range(n):
            track[_PREV_GX, i], track[_PREV_GY, i] = goals[i, 0], goals[i, 1]
    return arrivals


class EpisodeMetrics:
    """Accumulates every episode metric from one :class:`StepRecord` per step.

    The env calls :meth:`update` after each step and puts the returned flags in its infos; an
    offline replay of a log calls the same method, so both give identical numbers. The per-step
    work is one numba kernel here and one in the monitor, over preallocated state.
    """

    def __init__(self, config: MonitorConfig, setup: EpisodeSetup) -> None:
        self.config = config
        self.setup = setup
        self.monitor = DeadlockMonitor(config, setup)
        zones = np.asarray(setup.radii_m, float) + np.asarray(setup.max_speeds_mps, float) * (
            config.pcs_horizon_s
        )
        self.group_stall = GroupStallMonitor(zones)
        n = len(setup.radii_m)
        self.in_group_stall = np.zeros(n, dtype=bool)
        top = float(np.max(setup.max_speeds_mps)) if n else 0.0
        self._histogram = np.zeros(max(1, math.ceil(top / config.speed_bin_mps - 1e-9)), np.int64)
        self._steps = 0
        self._samples = np.zeros(1, dtype=np.int64)
        self._totals = np.array([0.0, 0.0, math.inf, math.inf])
        self._robot_contacts = 0
        self._wall_contacts = 0
        self._track = np.zeros((6, n))
        self._track[[_PREV_X, _PREV_Y]] = np.asarray(setup.starts_world, dtype=float).T
        self._order = np.arange(n)
        self._leg_start_pos = np.array(setup.starts_world, dtype=float)
        self._leg_start_time = np.full(n, math.nan)
        self._ever_arrived = np.zeros(n, dtype=bool)
        self._leg_times: list[float] = []
        self._leg_ratios: list[float] = []

    @property
    def _prev_goals(self) -> np.ndarray:
        """Goal each robot pursued before this step, ``(N, 2)``.

        A view of the kernel's state, made on access: a view kept in an attribute would come
        back from pickling as a detached copy.
        """
        return self._track[_PREV_GX : _PREV_GY + 1].T

    @property
    def _path(self) -> np.ndarray:
        """Distance travelled on the current leg, ``(N,)`` (a view, as :attr:`_prev_goals`)."""
        return self._track[_PATH]

    def update(self, record: StepRecord) -> MonitorFlags:
        """Fold one step into the metrics and return the monitor's per-robot flags."""
        if self._steps == 0:
            self._leg_start_time[:] = record.time_s - self.setup.dt_s
            self._prev_goals[:] = record.goals_world
        self._steps += 1
        flags = self.monitor.update(record)
        self.in_group_stall = self.group_stall.update(record.positions_world, flags.stalled)
        if _fold(
            (
                self.monitor.speeds, record.positions_world, record.goals_world, record.active,
                record.arrived,
            ),
            (self._track, self._order, self._totals, self._samples, self._histogram),
            self.config.v_halt_mps,
            self.config.speed_bin_mps,
        ):  # fmt: skip
            self._close_legs(record, self._prev_goals)
            self._prev_goals[:] = record.goals_world
        self._robot_contacts += record.new_robot_contacts
        self._wall_contacts += record.new_wall_contacts
        return flags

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
        samples = int(self._samples[0])
        speed_sum, max_speed, min_moving, min_sep_sq = (float(v) for v in self._totals)
        summary: dict[str, SummaryValue] = {
            "duration_s": duration,
            "max_speed_mps": max_speed,
            "min_moving_speed_mps": min_moving if min_moving < math.inf else None,
            "mean_speed_mps": speed_sum / samples if samples else None,
            "halts_single": mon.halts_single,
            "halts_multiple_separate": mon.halts_multiple_separate,
            "halts_multiple_overlapping": mon.halts_multiple_overlapping,
            "deadlocks": mon.deadlocks,
            "collisions": mon.collisions,
            "success_rate": goals / n if self.setup.episodic and n else None,
            "time_to_goal_s": _mean(self._leg_times),
            "goals_reached": goals,
            "goals_per_hour": goals / hours if hours else None,
            "path_length_ratio": _mean(self._leg_ratios),
            "robot_contacts": self._robot_contacts,
            "wall_contacts": self._wall_contacts,
            "contacts_per_hour": contacts / hours if hours else None,
            "min_separation_m": math.sqrt(min_sep_sq) if min_sep_sq < math.inf else None,
            "halt_time_s": mon.halted_steps * dt,
            "deadlock_time_s": mon.deadlock_steps * dt,
            "stuck_time_s": int(mon.stuck_steps.sum()) * dt,
            "stalls": mon.stalls,
            "stall_time_s": mon.stall_steps * dt,
            "group_stalls": self.group_stall.group_stalls,
            "group_stall_time_s": self.group_stall.group_stall_steps * dt,
            "stuck_time_per_robot_s": [int(k) * dt for k in mon.stuck_steps],
            "speed_histogram": [int(k) for k in self._histogram],
        }
        # NaN positions (a diverged policy) can still make a number non-finite: undefined too.
        return {
            k: None if isinstance(v, float) and not math.isfinite(v) else v
            for k, v in summary.items()
        }
