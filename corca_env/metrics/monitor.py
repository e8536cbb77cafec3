"""Deadlock monitor: halts, potentially-colliding-set (PCS) clusters and deadlocks, step by step.

Definitions (thresholds in :class:`~corca_env.config.MonitorConfig`):

* **Slow**: active, not at its goal, speed below ``v_halt_mps`` and turn rate below
  ``w_halt_radps`` in magnitude (a differential-drive robot turning in place is manoeuvring, not
  halted). **Halted**: slow for at least ``t_halt_s`` (consecutive control steps, each counted as
  ``dt_s``).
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
* **Collision or deadlock**: the two split the overlapping events; a cluster is classified at
  most once, by whichever comes first:

  - *collision*: a member touches another robot (:attr:`StepRecord.touching`);
  - *deadlock*: the cluster lasts ``t_deadlock_s`` with no member getting ``progress_eps_m``
    closer to its goal than when it joined the cluster (or since the cluster's last progress),
    and no member touched. Progress, or a member's goal changing, restarts the clock of the
    whole cluster.

  A cluster in contact is therefore never a deadlock, however long it stays pinned, and the
  counts satisfy ``overlapping = collisions + deadlocks + clusters that dissolved (or merged)
  unclassified``. The class is fixed when it is decided, so that the online flags, times and
  counts agree: a deadlock later pushed into contact stays a deadlock. Members of a deadlocked
  cluster are flagged ``in_deadlock`` while its clock is past ``t_deadlock_s`` (progress clears
  the flag, not the count); members of a cluster that is a collision (and did not merge with a
  deadlock) never are.
* **Stuck** (navground): active, not at its goal, speed below ``stuck_speed_mps``; no duration.
* **Stalled**: active, not at its goal, and not ``progress_eps_m`` closer to its goal for the
  last ``t_deadlock_s`` (a goal change restarts the clock). Unlike a deadlock it needs no halt,
  so it also catches robots that dither in place faster than ``v_halt_mps`` (a learned policy
  can); a *stall* is counted once each time a robot's clock passes ``t_deadlock_s``.

The three halt counts are the paper's Table 1 rows "a single robot halts", "several robots halt at
different locations" and "several robots halt at a single location (deadlock or collision)".

Implementation: one numba kernel per step, with no Python loop over robots and no allocation
but the returned flags. State lives in preallocated per-robot rows; a live cluster is keyed by
its *root*, the lowest robot index among its members, and its clock and marks live at the root's
index. Clusters are found by union-find over the pairs of *halted* robots only (O(m^2) for m
halted, nothing when fewer than two are), so large fleets cost O(N) per step while they move.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from corca_env.config import MonitorConfig
from corca_env.data_types import EpisodeSetup, StepRecord, fast_frozen

# Rows of the int64 state, shape (_INT_ROWS, N).
_SLOW = 0  # consecutive slow steps
_ROOT = 1  # cluster root of each robot, -1 outside any cluster
_SINCE = 2  # at a root: step of the cluster's formation or last progress
_COLLIDED = 3  # at a root: classified as a collision
_DEADLOCKED = 4  # at a root: classified as a deadlock
_STUCK = 5  # steps each robot was stuck
_NEW_ROOT = 6  # scratch: this step's roots
_ACC_SINCE = 7  # scratch, at a new root: latest clock of its parents
_ACC_BITS = 8  # scratch, at a new root: 1 has a parent, 2 a parent collided, 4 one deadlocked
_MARK = 9  # at a root: last step at which a member made progress
_IDX = 10  # scratch: indices of the halted robots
_PARENT = 11  # scratch: union-find parent of each halted robot (local index)
_SIZE = 12  # scratch: component size at each local root
_NP_SINCE = 13  # step of the robot's last progress towards its goal (or goal change)
_INT_ROWS = 14

# Rows of the float64 state, shape (_FLOAT_ROWS, N).
_SPEED = 0  # this step's linear speed
_REF_DIST = 1  # goal distance when the robot joined its cluster or the cluster last progressed
_REF_GX = 2  # the goal it then had
_REF_GY = 3
_ZONE = 4  # PCS zone radius
_DIST = 5  # scratch: this step's goal distance
_NP_REF = 6  # goal distance at the robot's last progress (inf: restart the clock)
_NP_GX = 7  # the goal it then had
_NP_GY = 8
_FLOAT_ROWS = 9

# Entries of the int64 counters.
_STEP = 0
_SINGLE = 1
_SEPARATE = 2
_OVERLAPPING = 3
_COLLISIONS = 4
_DEADLOCKS = 5
_HALTED_STEPS = 6  # robot-steps halted
_DEADLOCK_STEPS = 7  # robot-steps flagged in_deadlock
_CLUSTERED = 8  # robots in a cluster after the last step
_N_HALT = 9  # t_halt_s in steps
_N_DEADLOCK = 10  # t_deadlock_s in steps
_STALLS = 11
_STALL_STEPS = 12  # robot-steps flagged stalled
_COUNTERS = 13

# Rows of the per-step flags, shape (5, N): the fields of MonitorFlags, in order.
_F_HALTED, _F_OVERLAP, _F_DEADLOCK, _F_STUCK, _F_STALLED = 0, 1, 2, 3, 4


@dataclass(frozen=True)
class MonitorFlags:
    """Per-robot flags after a step, each a boolean array of shape ``(N,)``.

    Attributes:
        halted: Slow for at least ``t_halt_s`` while active and away from the goal.
        in_overlap: Halted and member of a cluster of overlapping zones.
        in_deadlock: Member of a deadlocked cluster whose no-progress clock is past
            ``t_deadlock_s``.
        stuck: Navground's stuck: speed below ``stuck_speed_mps`` with the task unfinished.
        stalled: No ``progress_eps_m`` of progress towards the goal for ``t_deadlock_s``.
    """

    halted: np.ndarray
    in_overlap: np.ndarray
    in_deadlock: np.ndarray
    stuck: np.ndarray
    stalled: np.ndarray


def steps_for(duration_s: float, dt_s: float) -> int:
    """Number of control steps that make up ``duration_s`` (at least one)."""
    return max(1, math.ceil(duration_s / dt_s - 1e-9))


@njit(cache=True)
def find_root(parent: np.ndarray, a: int) -> int:
    """Union-find root of ``a``, halving the path on the way."""
    while parent[a] != a:
        parent[a] = parent[parent[a]]
        a = parent[a]
    return a


@njit(cache=True)
def union_sets(parent: np.ndarray, a: int, b: int) -> None:
    """Join the sets of ``a`` and ``b``; the lower index becomes the root."""
    ra, rb = find_root(parent, a), find_root(parent, b)
    if ra < rb:
        parent[rb] = ra
    elif rb < ra:
        parent[ra] = rb


@njit(cache=True)
def _labels(adjacency: np.ndarray) -> np.ndarray:
    """Kernel of :func:`component_labels`."""
    m = adjacency.shape[0]
    parent = np.arange(m)
    for a in range(m):
        for b in range(a + 1, m):
            if adjacency[a, b]:
                union_sets(parent, a, b)
    for a in range(m):
        parent[a] = find_root(parent, a)
    return parent


def component_labels(adjacency: np.ndarray) -> np.ndarray:
    """Label each node by the lowest index in its connected component.

    The monitor groups halted robots with the same union-find; this dense form exposes it.

    Args:
        adjacency: Symmetric boolean matrix, shape ``(m, m)``.

    Returns:
        Integer labels, shape ``(m,)``.
    """
    return np.asarray(_labels(np.ascontiguousarray(adjacency, dtype=np.bool_)))


@njit(cache=True)
def _stall_clock(
    i: int,
    pos: np.ndarray,
    goals: np.ndarray,
    ints: np.ndarray,
    floats: np.ndarray,
    counts: np.ndarray,
    step: int,
    eps: float,
    flags: np.ndarray,
) -> None:
    """Restart robot ``i``'s no-progress clock on progress or a new goal, else flag a stall."""
    gx, gy = goals[i, 0], goals[i, 1]
    dist = math.hypot(gx - pos[i, 0], gy - pos[i, 1])
    if dist <= floats[_NP_REF, i] - eps or gx != floats[_NP_GX, i] or gy != floats[_NP_GY, i]:
        floats[_NP_REF, i], floats[_NP_GX, i], floats[_NP_GY, i] = dist, gx, gy
        ints[_NP_SINCE, i] = step
        return
    waited = step - ints[_NP_SINCE, i]
    if waited >= counts[_N_DEADLOCK]:
        flags[_F_STALLED, i] = True
        counts[_STALL_STEPS] += 1
        counts[_STALLS] += waited == counts[_N_DEADLOCK]


@njit(cache=True)
def _step(
    record: tuple[np.ndarray, ...],
    state: tuple[np.ndarray, np.ndarray, np.ndarray],
    params: np.ndarray,
    flags: np.ndarray,
) -> None:
    """Advance the monitor by one step (definitions in the module docstring); fill ``flags``.

    ``record`` is the step's ``(velocities, turn rates, active, at_goal, positions, goals,
    touching)``, ``state`` the monitor's ``(ints, floats, counts)``, both plain tuples (numba
    reads those in C, a named tuple in Python); ``params`` holds ``v_halt_mps, w_halt_radps,
    stuck_speed_mps, progress_eps_m``; ``flags`` arrives all False.
    """
    vel, turn, active, at_goal, pos, goals, touching = record
    ints, floats, counts = state
    n = vel.shape[0]
    counts[_STEP] += 1
    step = counts[_STEP]
    v_halt, w_halt, v_stuck, eps = params[0], params[1], params[2], params[3]
    n_halt = counts[_N_HALT]
    idx, root = ints[_IDX], ints[_ROOT]
    m = 0
    onsets = 0
    for i in range(n):
        speed = math.hypot(vel[i, 0], vel[i, 1])
        floats[_SPEED, i] = speed
        unfinished = active[i] and not at_goal[i]
        if unfinished and speed < v_halt and abs(turn[i]) < w_halt:
            ints[_SLOW, i] += 1
            if ints[_SLOW, i] >= n_halt:
                flags[_F_HALTED, i] = True
                idx[m] = i
                m += 1
                onsets += ints[_SLOW, i] == n_halt
        else:
            ints[_SLOW, i] = 0
        if unfinished and speed < v_stuck:
            flags[_F_STUCK, i] = True
            ints[_STUCK, i] += 1
        if unfinished:
            _stall_clock(i, pos, goals, ints, floats, counts, step, eps, flags)
        else:
            floats[_NP_REF, i] = math.inf
    counts[_HALTED_STEPS] += m
    if m < 2:
        counts[_SINGLE] += onsets  # at most one: the only halted robot has just halted
        if counts[_CLUSTERED]:  # the clusters of the previous step end here
            root[:] = -1
            counts[_CLUSTERED] = 0
        return

    # Clusters: connected components of the zone-overlap graph among the halted robots.
    parent, size, new, zone = ints[_PARENT], ints[_SIZE], ints[_NEW_ROOT], floats[_ZONE]
    for a in range(m):
        parent[a] = a
        size[a] = 0
    for a in range(m):
        i = idx[a]
        for b in range(a + 1, m):
            j = idx[b]
            dx, dy = pos[i, 0] - pos[j, 0], pos[i, 1] - pos[j, 1]
            reach = zone[i] + zone[j]
            if dx * dx + dy * dy < reach * reach:
                union_sets(parent, a, b)
    for a in range(m):
        parent[a] = find_root(parent, a)
        size[parent[a]] += 1
    new[:] = -1
    clustered = 0
    for a in range(m):
        i = idx[a]
        if size[parent[a]] >= 2:
            new[i] = idx[parent[a]]
            flags[_F_OVERLAP, i] = True
            clustered += 1
        elif ints[_SLOW, i] == n_halt:
            counts[_SEPARATE] += 1
    counts[_CLUSTERED] = clustered
    changed = False
    for i in range(n):
        if new[i] != root[i]:
            changed = True
            break
    if changed:
        _regroup(pos, goals, ints, floats, counts, step)
    if clustered:
        _advance(pos, goals, touching, ints, floats, counts, step, eps, flags)


@njit(cache=True)
def _regroup(
    pos: np.ndarray,
    goals: np.ndarray,
    ints: np.ndarray,
    floats: np.ndarray,
    counts: np.ndarray,
    step: int,
) -> None:
    """Membership changed: count formations, give each cluster its inherited clock and marks."""
    n = pos.shape[0]
    new, root = ints[_NEW_ROOT], ints[_ROOT]
    since, collided, deadlocked = ints[_SINCE], ints[_COLLIDED], ints[_DEADLOCKED]
    acc_since, acc_bits = ints[_ACC_SINCE], ints[_ACC_BITS]
    for r in range(n):
        if new[r] == r:
            acc_since[r] = -1
            acc_bits[r] = 0
    for i in range(n):  # read every parent before any cluster's entry is overwritten
        r, p = new[i], root[i]
        if r >= 0 and p >= 0:
            acc_since[r] = max(acc_since[r], since[p])
            acc_bits[r] |= 1 | (collided[p] << 1) | (deadlocked[p] << 2)
    for r in range(n):
        if new[r] != r:
            continue
        if acc_bits[r] & 1:
            since[r] = acc_since[r]
            collided[r] = (acc_bits[r] >> 1) & 1
            deadlocked[r] = (acc_bits[r] >> 2) & 1
        else:
            counts[_OVERLAPPING] += 1
            since[r], collided[r], deadlocked[r] = step, 0, 0
    for i in range(n):
        if new[i] >= 0 and root[i] < 0:  # newcomer: its progress is measured from here
            floats[_REF_GX, i], floats[_REF_GY, i] = goals[i, 0], goals[i, 1]
            floats[_REF_DIST, i] = math.hypot(goals[i, 0] - pos[i, 0], goals[i, 1] - pos[i, 1])
        root[i] = new[i]


@njit(cache=True)
def _advance(
    pos: np.ndarray,
    goals: np.ndarray,
    touching: np.ndarray,
    ints: np.ndarray,
    floats: np.ndarray,
    counts: np.ndarray,
    step: int,
    eps: float,
    flags: np.ndarray,
) -> None:
    """Apply this step's progress, contacts and clocks to the clusters; flag deadlocks."""
    n = pos.shape[0]
    root, since, mark = ints[_ROOT], ints[_SINCE], ints[_MARK]
    collided, deadlocked = ints[_COLLIDED], ints[_DEADLOCKED]
    dist, ref_dist, ref_gx, ref_gy = (
        floats[_DIST],
        floats[_REF_DIST],
        floats[_REF_GX],
        floats[_REF_GY],
    )
    moved = False
    for i in range(n):
        r = root[i]
        if r < 0:
            continue
        gx, gy = goals[i, 0], goals[i, 1]
        dist[i] = math.hypot(gx - pos[i, 0], gy - pos[i, 1])
        if ref_dist[i] - dist[i] >= eps or ref_gx[i] != gx or ref_gy[i] != gy:
            mark[r] = step
            moved = True
    if moved:  # progress restarts the clock of the whole cluster and re-bases its members
        for i in range(n):
            r = root[i]
            if r >= 0 and mark[r] == step:
                since[r] = step
                ref_dist[i], ref_gx[i], ref_gy[i] = dist[i], goals[i, 0], goals[i, 1]
    for i in range(n):  # contacts first: a cluster touching at its deadline is a collision
        r = root[i]
        if r >= 0 and touching[i] and not collided[r] and not deadlocked[r]:
            collided[r] = 1
            counts[_COLLISIONS] += 1
    n_deadlock = counts[_N_DEADLOCK]
    for i in range(n):
        r = root[i]
        if r < 0 or step - since[r] < n_deadlock:
            continue
        if not collided[r] and not deadlocked[r]:
            deadlocked[r] = 1
            counts[_DEADLOCKS] += 1
        if deadlocked[r]:
            flags[_F_DEADLOCK, i] = True
            counts[_DEADLOCK_STEPS] += 1


class DeadlockMonitor:
    """Online halt / PCS-cluster / deadlock classifier fed one :class:`StepRecord` per step.

    Event counts and robot-step tallies are read-only properties; per-robot flags come back from
    :meth:`update`.
    """

    def __init__(self, config: MonitorConfig, setup: EpisodeSetup) -> None:
        self.config = config
        n = len(setup.radii_m)
        self._ints = np.zeros((_INT_ROWS, n), dtype=np.int64)
        self._ints[_ROOT] = -1
        self._floats = np.zeros((_FLOAT_ROWS, n))
        self._floats[_NP_REF] = math.inf
        self._floats[[_NP_GX, _NP_GY]] = math.nan
        self._floats[_ZONE] = np.asarray(setup.radii_m, float) + (
            np.asarray(setup.max_speeds_mps, float) * config.pcs_horizon_s
        )
        self._counts = np.zeros(_COUNTERS, dtype=np.int64)
        self._counts[_N_HALT] = steps_for(config.t_halt_s, setup.dt_s)
        self._counts[_N_DEADLOCK] = steps_for(config.t_deadlock_s, setup.dt_s)
        self._params = np.array(
            [config.v_halt_mps, config.w_halt_radps, config.stuck_speed_mps, config.progress_eps_m]
        )

    def update(self, record: StepRecord) -> MonitorFlags:
        """Advance by one step and return the per-robot flags (fresh arrays each step)."""
        flags = np.zeros((5, self._floats.shape[1]), dtype=np.bool_)
        _step(
            (
                record.velocities_world, record.turn_rates_radps, record.active,
                record.at_goal, record.positions_world, record.goals_world, record.touching,
            ),
            (self._ints, self._floats, self._counts),
            self._params,
            flags,
        )  # fmt: skip
        return fast_frozen(
            MonitorFlags, halted=flags[0], in_overlap=flags[1], in_deadlock=flags[2],
            stuck=flags[3], stalled=flags[4],
        )  # fmt: skip

    @property
    def speeds(self) -> np.ndarray:
        """Linear speed of each robot at the last step, shape ``(N,)``.

        A view of the state that the next update overwrites; views are made on access so that a
        pickled monitor keeps working.
        """
        return self._floats[_SPEED]

    @property
    def halts_single(self) -> int:
        """Onsets with no other robot halted."""
        return int(self._counts[_SINGLE])

    @property
    def halts_multiple_separate(self) -> int:
        """Onsets while others are halted, zone overlapping none of them."""
        return int(self._counts[_SEPARATE])

    @property
    def halts_multiple_overlapping(self) -> int:
        """Cluster formations."""
        return int(self._counts[_OVERLAPPING])

    @property
    def collisions(self) -> int:
        """Clusters classified as collisions (a member touched another robot first)."""
        return int(self._counts[_COLLISIONS])

    @property
    def deadlocks(self) -> int:
        """Clusters classified as deadlocks (``t_deadlock_s`` without progress or contact)."""
        return int(self._counts[_DEADLOCKS])

    @property
    def halted_steps(self) -> int:
        """Robot-steps flagged ``halted``."""
        return int(self._counts[_HALTED_STEPS])

    @property
    def deadlock_steps(self) -> int:
        """Robot-steps flagged ``in_deadlock``."""
        return int(self._counts[_DEADLOCK_STEPS])

    @property
    def stalls(self) -> int:
        """Times a robot's no-progress clock passed ``t_deadlock_s``."""
        return int(self._counts[_STALLS])

    @property
    def stall_steps(self) -> int:
        """Robot-steps flagged ``stalled``."""
        return int(self._counts[_STALL_STEPS])

    @property
    def stuck_steps(self) -> np.ndarray:
        """Steps each robot was flagged ``stuck``, shape ``(N,)`` (a copy)."""
        return self._ints[_STUCK].copy()
