"""Deadlock monitor: halts, potentially-colliding-set (PCS) clusters and deadlocks, step by step.

Definitions (thresholds in :class:`~corca_env.config.MonitorConfig`):

* **Slow**: active, not at its goal, speed below ``v_halt_mps``. **Halted**: slow for at least
  ``t_halt_s`` (consecutive control steps, each counted as ``dt_s``).
* **Zone** (the robot's potentially colliding set): disc of radius
  ``radius + max_speed * pcs_horizon_s`` about its centre. Two halted robots are *at one location*
  when their zones overlap; a **cluster** is a connected component, with at least two members, of
  the zone-overlap graph among halted robots.
* **Halt events**, classified when a robot becomes halted (its *onset*):

  - *single*: no other robot is halted at that step;
  - *multiple separate*: others are halted, but its zone overlaps none of theirs;
  - *multiple overlapping*: counted once per cluster **formation**, i.e. once for every cluster
    none of whose members was in a cluster at the previous step, whether it forms through an
    onset or because halted robots creep into overlap. A robot that joins an existing cluster
    adds no event (the cluster was counted when it formed).

* **Cluster continuity**: a cluster continues while it keeps at least one member of the previous
  step's cluster. On a **merge** the result inherits the OR of the parents' collision/deadlock
  marks, so nothing is counted again, and its no-progress clock starts at the latest of the
  parents' clocks (the most recent progress of any member). On a **split** every piece inherits
  the parent's clock and marks, and no piece counts as a formation. A cluster ends when fewer
  than two of its robots remain halted and overlapping; if they halt next to each other again
  later, that is a new formation.
* **Collision**: a cluster in which some member is touching another robot
  (:attr:`StepRecord.touching`); counted once per cluster, the first time it happens.
* **Deadlock**: a cluster that lasts ``t_deadlock_s`` with no member getting ``progress_eps_m``
  closer to its goal than when it joined the cluster (or since the cluster's last progress).
  Progress, or a member's goal changing, restarts the clock of the whole cluster. Counted once per
  cluster, the first time its clock reaches ``t_deadlock_s``; while the clock is past it, members
  are flagged ``in_deadlock``. Collision and deadlock are independent marks: a cluster pinned
  together in contact for ``t_deadlock_s`` is both.
* **Stuck** (navground): active, not at its goal, speed below ``stuck_speed_mps``; no duration.

The three halt counts are the paper's Table 1 rows "a single robot halts", "several robots halt at
different locations" and "several robots halt at a single location (deadlock or collision)".
Speed is the linear speed only (the record has no turn rate), so a differential-drive robot that
turns on the spot for longer than ``t_halt_s`` away from its goal reads as halted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from corca_env.config import MonitorConfig
from corca_env.data_types import EpisodeSetup, StepRecord


@dataclass(frozen=True)
class MonitorFlags:
    """Per-robot flags after a step, each a boolean array of shape ``(N,)``.

    Attributes:
        halted: Slow for at least ``t_halt_s`` while active and away from the goal.
        in_overlap: Halted and member of a cluster of overlapping zones.
        in_deadlock: Member of a cluster whose no-progress clock has reached ``t_deadlock_s``.
        stuck: Navground's stuck: speed below ``stuck_speed_mps`` with the task unfinished.
    """

    halted: np.ndarray
    in_overlap: np.ndarray
    in_deadlock: np.ndarray
    stuck: np.ndarray


def steps_for(duration_s: float, dt_s: float) -> int:
    """Number of control steps that make up ``duration_s`` (at least one)."""
    return max(1, math.ceil(duration_s / dt_s - 1e-9))


def component_labels(adjacency: np.ndarray) -> np.ndarray:
    """Label each node by the lowest index in its connected component.

    Args:
        adjacency: Symmetric boolean matrix, shape ``(m, m)``, with a true diagonal.

    Returns:
        Integer labels, shape ``(m,)``; min-label propagation, one vectorized pass per hop.
    """
    m = adjacency.shape[0]
    labels = np.arange(m)
    while True:
        spread = np.where(adjacency, labels[None, :], m).min(axis=1)
        if np.array_equal(spread, labels):
            return labels
        labels = spread


class DeadlockMonitor:
    """Online halt / PCS-cluster / deadlock classifier fed one :class:`StepRecord` per step.

    A live cluster is keyed by its *root*, the lowest robot index among its members; its clock and
    marks live in per-robot arrays at the root's index, so a cluster whose membership did not
    change costs only array operations. Event counts are public attributes; per-robot flags come
    back from :meth:`update`.

    Attributes:
        halts_single: Onsets with no other robot halted.
        halts_multiple_separate: Onsets while others are halted, zone overlapping none of them.
        halts_multiple_overlapping: Cluster formations.
        collisions: Clusters in which a member touched another robot.
        deadlocks: Clusters that went ``t_deadlock_s`` without progress.
    """

    def __init__(self, config: MonitorConfig, setup: EpisodeSetup) -> None:
        self.config = config
        n = len(setup.radii_m)
        self._zone = np.asarray(setup.radii_m, float) + (
            np.asarray(setup.max_speeds_mps, float) * config.pcs_horizon_s
        )
        self._n_halt = steps_for(config.t_halt_s, setup.dt_s)
        self._n_deadlock = steps_for(config.t_deadlock_s, setup.dt_s)
        self._step = 0
        self._slow_steps = np.zeros(n, dtype=np.int64)
        self._halted = np.zeros(n, dtype=bool)
        self._root = np.full(n, -1, dtype=np.int64)
        self._since = np.zeros(n, dtype=np.int64)
        self._collided = np.zeros(n, dtype=bool)
        self._deadlocked = np.zeros(n, dtype=bool)
        self._ref_dist = np.zeros(n)
        self._ref_goal = np.zeros((n, 2))
        self._adjacency_key = b""
        self.halts_single = 0
        self.halts_multiple_separate = 0
        self.halts_multiple_overlapping = 0
        self.collisions = 0
        self.deadlocks = 0

    def update(self, record: StepRecord, speeds: np.ndarray | None = None) -> MonitorFlags:
        """Advance by one step and return the per-robot flags.

        Args:
            record: The world after the step.
            speeds: ``|velocities_world|`` per robot, if the caller already has it.
        """
        cfg = self.config
        self._step += 1
        if speeds is None:
            speeds = np.hypot(record.velocities_world[:, 0], record.velocities_world[:, 1])
        unfinished = record.active & ~record.at_goal
        slow = unfinished & (speeds < cfg.v_halt_mps)
        self._slow_steps = np.where(slow, self._slow_steps + 1, 0)
        halted = self._slow_steps >= self._n_halt
        stuck = unfinished & (speeds < cfg.stuck_speed_mps)
        onset = halted & ~self._halted
        self._halted = halted
        if np.count_nonzero(halted) < 2:
            if onset.any():  # the only halted robot has just halted: nobody else is
                self.halts_single += 1
            if self._adjacency_key:  # the clusters of the previous step end here
                self._root = np.full_like(self._root, -1)
                self._adjacency_key = b""
            none = np.zeros_like(halted)
            return MonitorFlags(halted, none, none.copy(), stuck)
        root = self._roots(record.positions_world, halted)
        in_overlap = root >= 0
        self.halts_multiple_separate += int(np.count_nonzero(onset & ~in_overlap))
        if root is not self._root and not np.array_equal(root, self._root):
            self._regroup(root, record)
        self._root = root
        in_deadlock = self._advance(record) if in_overlap.any() else np.zeros_like(halted)
        return MonitorFlags(halted, in_overlap, in_deadlock, stuck)

    def _roots(self, positions: np.ndarray, halted: np.ndarray) -> np.ndarray:
        """Root (lowest member index) of each halted robot's cluster; -1 outside any cluster.

        Returns the previous array itself when the halted set and its overlap graph are unchanged.
        """
        idx = np.flatnonzero(halted)
        pos = positions[idx]
        delta = pos[:, None, :] - pos[None, :, :]
        reach = self._zone[idx][:, None] + self._zone[idx][None, :]
        adjacency = np.einsum("ijk,ijk->ij", delta, delta) < reach * reach
        key = halted.tobytes() + adjacency.tobytes()
        if key == self._adjacency_key:
            return self._root
        self._adjacency_key = key
        labels = component_labels(adjacency)
        grouped = np.bincount(labels, minlength=len(idx))[labels] >= 2
        root = np.full(len(halted), -1, dtype=np.int64)
        root[idx[grouped]] = idx[labels[grouped]]
        return root

    def _regroup(self, root: np.ndarray, record: StepRecord) -> None:
        """Membership changed: count formations, give each cluster its inherited clock and marks."""
        since, collided, deadlocked = (
            self._since.copy(),
            self._collided.copy(),
            self._deadlocked.copy(),
        )
        for r in np.unique(root[root >= 0]):
            members = root == r
            parents = np.unique(self._root[members & (self._root >= 0)])
            if parents.size == 0:
                self.halts_multiple_overlapping += 1
                since[r], collided[r], deadlocked[r] = self._step, False, False
            else:
                since[r] = self._since[parents].max()
                collided[r] = self._collided[parents].any()
                deadlocked[r] = self._deadlocked[parents].any()
        self._since, self._collided, self._deadlocked = since, collided, deadlocked
        newcomers = (root >= 0) & (self._root < 0)
        self._ref_goal[newcomers] = record.goals_world[newcomers]
        self._ref_dist[newcomers] = np.hypot(
            *(record.goals_world[newcomers] - record.positions_world[newcomers]).T
        )

    def _advance(self, record: StepRecord) -> np.ndarray:
        """Apply this step's progress, contacts and clocks to the clusters; flag deadlocks."""
        members = np.flatnonzero(self._root >= 0)
        roots = self._root[members]
        goals = record.goals_world[members]
        dist = np.hypot(*(goals - record.positions_world[members]).T)
        moved_on = (self._ref_dist[members] - dist >= self.config.progress_eps_m) | (
            self._ref_goal[members] != goals
        ).any(axis=1)
        if moved_on.any():
            restart = np.isin(roots, roots[moved_on])
            self._since[roots[moved_on]] = self._step
            self._ref_dist[members[restart]] = dist[restart]
            self._ref_goal[members[restart]] = goals[restart]
        if record.touching.any():
            touched = roots[record.touching[members] & ~self._collided[roots]]
            self.collisions += len(np.unique(touched))
            self._collided[touched] = True
        late = self._step - self._since[roots] >= self._n_deadlock
        in_deadlock = np.zeros(len(self._root), dtype=bool)
        if late.any():
            in_deadlock[members[late]] = True
            fresh = roots[late & ~self._deadlocked[roots]]
            self.deadlocks += len(np.unique(fresh))
            self._deadlocked[fresh] = True
        return in_deadlock
