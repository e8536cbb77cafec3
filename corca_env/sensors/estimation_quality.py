"""Scoring an estimated neighbour table against the truth (evaluation only; policies never can).

Per robot and step, the estimates are matched to the other active robots greedily, nearest pair
first, within ``match_m``. Recall counts the true neighbours within ``recall_range_m`` that got a
match, among those in line of sight of the robot's centre (no known wall between the centres; a
sonar cannot see through walls, exact perception can); ``recall_2p5m_all`` counts every one,
also those behind walls. Errors are those of matched pairs (so they are capped by ``match_m``:
read them with the recall and ghost rate beside them); a ghost is an estimate that matched no
robot.

Optionally (:meth:`EstimationQuality.update` given each step's first returns, see
:func:`first_returns`), recall is also split by what a sonar could know: ``recall_2p5m_visible``
counts the neighbours that one of the robot's beams returns from first at that step, and
``recall_2p5m_seen_1s`` those that were such a first return within the last second. A robot in
a beam gap or behind another robot the whole time cannot be in a sonar-only estimate; these two
say how much of the recall's shortfall that is. They are added beside the other numbers, which
they do not change.

One step of every robot is one compiled call (:func:`score_step`).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from corca_env.geometry import footprint_edges, ray_segment_hit, segment_blocked, world_ray

# counters accumulated by score_step
NEAR, NEAR_ALL, FOUND, FOUND_ALL, GHOSTS, ROBOT_STEPS = range(6)
NEAR_VISIBLE, FOUND_VISIBLE, NEAR_RECENT, FOUND_RECENT = range(6, 10)
NUM_COUNTERS = 10
RECENT_S = 1.0
"""A neighbour that was a first return within this many seconds counts as recently seen."""


@numba.njit(cache=True)
def first_returns(
    poses: np.ndarray, rays_body: np.ndarray, per: int, walls: np.ndarray, corners: np.ndarray
) -> np.ndarray:
    """Which robots each robot's beams return from first (evaluation only: reads the truth).

    Args:
        poses: ``(N, 3)`` true poses.
        rays_body: ``(R, 3)`` the sonar's rays in the body frame ``(x, y, direction)``,
            transducer-major.
        per: Rays per transducer (its reading is the nearest of their returns).
        walls: ``(W, 4)`` wall segments.
        corners: ``(4, 2)`` footprint corners in the body frame, in order around the box.

    Returns:
        ``(N, N)`` bool: ``[i, j]`` when a transducer of robot ``i`` returns from robot ``j``'s
        footprint: the nearest return of its rays lies on it, before any wall or other robot.
    """
    n = poses.shape[0]
    boxes = footprint_edges(poses, corners)
    seen = np.zeros((n, n), dtype=np.bool_)
    for i in range(n):
        c, s = math.cos(poses[i, 2]), math.sin(poses[i, 2])
        best, hit = math.inf, -1
        for r in range(rays_body.shape[0]):
            if r % per == 0:
                best, hit = math.inf, -1  # a new transducer
            mx, my, angle = rays_body[r, 0], rays_body[r, 1], rays_body[r, 2]
            ox, oy, dx, dy = world_ray(poses[i], c, s, mx, my, angle)
            wall = best
            for w in range(walls.shape[0]):
                wall = ray_segment_hit(ox, oy, dx, dy, walls[w], wall)
            if wall < best:
                best, hit = wall, -1
            for j in range(n):
                if j != i:
                    for e in range(4):
                        d = ray_segment_hit(ox, oy, dx, dy, boxes[j, e], best)
                        if d < best:
                            best, hit = d, j
            if r % per == per - 1 and hit >= 0:
                seen[i, hit] = True
    return seen


@numba.njit(cache=True)
def score_step(
    truth: tuple[np.ndarray, np.ndarray, np.ndarray],
    estimate: tuple[np.ndarray, np.ndarray],
    walls: np.ndarray,
    recall_range_m: float,
    match_m: float,
    counters: np.ndarray,
    seen_s: np.ndarray,
    errors: np.ndarray,
    start: int,
) -> int:
    """Match and score one step of every robot; add to ``counters`` in place.

    Greedy matching: the closest (estimate, robot) pair of those still both unmatched, ties to
    the lower estimate then robot index, until the closest left is farther than ``match_m``.

    Args:
        truth: ``(positions (N, 2), velocities (N, 2), active (N,))``: true centres and
            velocities, and the robots that take part (inactive ones are neither observers nor
            truth). A plain tuple: numba types it in C.
        estimate: ``(table (N, K, 5), counts (N,))``: estimates ``(rel_px, rel_py, vx, vy,
            radius)`` and how many per robot.
        walls: ``(W, 4)`` known walls (line of sight for recall).
        recall_range_m: True neighbours within this centre distance count for recall.
        match_m: Largest centre distance of a match.
        counters: ``(NUM_COUNTERS,)`` int64 totals (``NEAR`` ... ``FOUND_RECENT``), in place.
        seen_s: ``(N, N)`` seconds since robot ``j`` was last a first return of robot ``i``'s
            beams (0: now; inf: never), or ``(0, 0)`` to skip the visibility counters.
        errors: ``(2, capacity)`` position and velocity errors of matched pairs; this step's
            go to columns ``start`` on, which must leave room for ``N * (N - 1)``.
        start: Matched pairs recorded so far.

    Returns:
        Matched pairs recorded after this step.
    """
    positions, velocities, active = truth
    table, counts = estimate
    n = positions.shape[0]
    width = table.shape[1]
    # candidate pairs within match_m, by (gap, estimate, robot): the greedy matching takes
    # the first whose estimate and robot are both still free
    cand_gap = np.empty(width * n)
    cand_e = np.empty(width * n, dtype=np.int64)
    cand_j = np.empty(width * n, dtype=np.int64)
    used_e = np.zeros(width, dtype=np.bool_)
    used_r = np.zeros(n, dtype=np.bool_)
    matched = np.zeros(n, dtype=np.bool_)
    match_sq, recall_sq = match_m * match_m, recall_range_m * recall_range_m
    m = start
    for i in range(n):
        if not active[i]:
            continue
        counters[ROBOT_STEPS] += 1
        k = int(counts[i])
        used_r[:] = False
        matched[:] = False
        candidates = 0
        for e in range(k):
            used_e[e] = False
            ex = positions[i, 0] + table[i, e, 0]
            ey = positions[i, 1] + table[i, e, 1]
            for j in range(n):
                if not active[j] or j == i:
                    continue
                gx, gy = ex - positions[j, 0], ey - positions[j, 1]
                gap_sq = gx * gx + gy * gy
                if gap_sq > match_sq:
                    continue
                gap = math.sqrt(gap_sq)
                slot = candidates  # insertion after equal gaps keeps (estimate, robot) order
                while slot > 0 and cand_gap[slot - 1] > gap:
                    cand_gap[slot] = cand_gap[slot - 1]
                    cand_e[slot], cand_j[slot] = cand_e[slot - 1], cand_j[slot - 1]
                    slot -= 1
                cand_gap[slot], cand_e[slot], cand_j[slot] = gap, e, j
                candidates += 1
        pairs = 0
        for c in range(candidates):
            e, j = cand_e[c], cand_j[c]
            if used_e[e] or used_r[j]:
                continue
            used_e[e] = used_r[j] = matched[j] = True
            errors[0, m] = cand_gap[c]
            vx = table[i, e, 2] - velocities[j, 0]
            vy = table[i, e, 3] - velocities[j, 1]
            errors[1, m] = math.sqrt(vx * vx + vy * vy)
            m += 1
            pairs += 1
        counters[GHOSTS] += int(counts[i]) - pairs
        for j in range(n):
            if not active[j] or j == i:
                continue
            gx, gy = positions[j, 0] - positions[i, 0], positions[j, 1] - positions[i, 1]
            if gx * gx + gy * gy > recall_sq:
                continue
            counters[NEAR_ALL] += 1
            counters[FOUND_ALL] += matched[j]
            if segment_blocked(
                positions[i, 0], positions[i, 1], positions[j, 0], positions[j, 1], walls
            ):
                continue
            counters[NEAR] += 1
            counters[FOUND] += matched[j]
            if seen_s.shape[0] == n:
                if seen_s[i, j] == 0.0:
                    counters[NEAR_VISIBLE] += 1
                    counters[FOUND_VISIBLE] += matched[j]
                if seen_s[i, j] <= RECENT_S:
                    counters[NEAR_RECENT] += 1
                    counters[FOUND_RECENT] += matched[j]
    return m


class EstimationQuality:
    """Accumulates recall, matched errors and ghosts over the steps of one or more episodes.

    Args:
        walls: ``(W, 2, 2)`` known walls (for line of sight).
        recall_range_m: True neighbours whose centre is within this distance count for recall.
        match_m: Largest centre distance of a match.
        dt_s: Time between updates (for the time since a neighbour was last seen).
    """

    def __init__(
        self,
        walls: np.ndarray | None = None,
        recall_range_m: float = 2.5,
        match_m: float = 0.5,
        dt_s: float = 0.1,
    ) -> None:
        if not dt_s > 0:
            raise ValueError(f"dt_s={dt_s!r} is not allowed: expected a value > 0")
        self.dt_s = float(dt_s)
        self._seen_s = np.zeros((0, 0))
        self._unseen = np.zeros((0, 0))  # passed when no first returns are given
        self.walls = np.zeros((0, 4))
        if walls is not None:
            self.reset_walls(walls)
        self.recall_range_m = float(recall_range_m)
        self.match_m = float(match_m)
        self.counters = np.zeros(NUM_COUNTERS, dtype=np.int64)
        self._errors = np.empty((2, 1024))  # matched pairs' position and velocity errors
        self._matched = 0

    def reset_walls(self, walls: np.ndarray) -> None:
        """Use another wall map from now on (a new episode's: forgets who was seen when)."""
        self.walls = np.ascontiguousarray(np.asarray(walls, dtype=np.float64).reshape(-1, 4))
        self._seen_s = np.zeros((0, 0))

    def update(
        self,
        positions: np.ndarray,
        velocities: np.ndarray,
        active: np.ndarray,
        table: np.ndarray,
        counts: np.ndarray,
        first_return: np.ndarray | None = None,
    ) -> None:
        """Score one step (arguments as :func:`score_step`).

        Args:
            positions: ``(N, 2)`` true centres.
            velocities: ``(N, 2)`` true velocities.
            active: ``(N,)`` robots that take part.
            table: ``(N, K, 5)`` estimates.
            counts: ``(N,)`` estimates per robot.
            first_return: Optional ``(N, N)`` :func:`first_returns` of this step; given every
                step, the visible and recently-seen recalls are counted too.
        """
        n = len(positions)
        if first_return is not None:
            if self._seen_s.shape != (n, n):
                self._seen_s = np.full((n, n), np.inf)
            self._seen_s = np.where(first_return, 0.0, self._seen_s + self.dt_s)
        needed = self._matched + n * max(n - 1, 0)
        if needed > self._errors.shape[1]:  # grow geometrically: amortized O(1) per pair
            grown = np.empty((2, max(needed, 2 * self._errors.shape[1])))
            grown[:, : self._matched] = self._errors[:, : self._matched]
            self._errors = grown
        self._matched = score_step(
            (np.asarray(positions, dtype=np.float64), np.asarray(velocities, dtype=np.float64),
             np.asarray(active, dtype=np.bool_)),
            (np.asarray(table, dtype=np.float64), np.asarray(counts, dtype=np.int64)),
            self.walls, self.recall_range_m, self.match_m, self.counters,
            self._seen_s if first_return is not None else self._unseen, self._errors,
            self._matched,
        )  # fmt: skip

    @property
    def matched_errors(self) -> np.ndarray:
        """``(2, pairs)`` position (m) and velocity (m/s) errors of every matched pair so far."""
        return self._errors[:, : self._matched]

    def summary(self) -> dict[str, float]:
        """Recall, median and p90 errors of matched estimates, ghosts per robot-step.

        ``recall_2p5m_visible`` and ``recall_2p5m_seen_1s`` are there only when
        :meth:`update` was given the first returns.
        """
        pos, vel = self.matched_errors
        c = self.counters

        def median_p90(values: np.ndarray) -> tuple[float, float]:
            if not len(values):
                return float("nan"), float("nan")
            median, p90 = np.percentile(values, (50, 90))  # one partition for both
            return float(median), float(p90)

        def ratio(num: int, den: int) -> float:
            return int(num) / int(den) if den else float("nan")

        pos_median, pos_p90 = median_p90(pos)
        vel_median, vel_p90 = median_p90(vel)
        out = {
            "recall_2p5m": ratio(c[FOUND], c[NEAR]),
            "recall_2p5m_all": ratio(c[FOUND_ALL], c[NEAR_ALL]),
            "position_error_median_m": pos_median,
            "position_error_p90_m": pos_p90,
            "velocity_error_median_mps": vel_median,
            "velocity_error_p90_mps": vel_p90,
            "ghosts_per_robot_step": int(c[GHOSTS]) / max(int(c[ROBOT_STEPS]), 1),
        }
        if self._seen_s.size:  # update() was given the first returns
            out["recall_2p5m_visible"] = ratio(c[FOUND_VISIBLE], c[NEAR_VISIBLE])
            out["recall_2p5m_seen_1s"] = ratio(c[FOUND_RECENT], c[NEAR_RECENT])
        return out
