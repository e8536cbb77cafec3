"""Scoring an estimated neighbour table against the truth (evaluation only; policies never can).

Per robot and step, the estimates are matched to the other active robots greedily, nearest pair
first, within ``match_m``. Recall counts the true neighbours within ``recall_range_m`` that got a
match, among those in line of sight of the robot's centre (no known wall between the centres; a
sonar cannot see through walls, exact perception can); ``recall_2p5m_all`` counts every one,
also those behind walls. Errors are those of matched pairs (so they are capped by ``match_m``:
read them with the recall and ghost rate beside them); a ghost is an estimate that matched no
robot.
"""

from __future__ import annotations

import numpy as np

from corca_env.geometry import segments_cross


def match_step(
    positions: np.ndarray,
    velocities: np.ndarray,
    active: np.ndarray,
    table: np.ndarray,
    counts: np.ndarray,
    match_m: float = 0.5,
) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Greedy nearest matching of every robot's estimates to the true other robots.

    Args:
        positions: ``(N, 2)`` true centres.
        velocities: ``(N, 2)`` true velocities.
        active: ``(N,)`` robots that take part (inactive ones are neither observers nor truth).
        table: ``(N, K, 5)`` estimates ``(rel_px, rel_py, vx, vy, radius)``.
        counts: ``(N,)`` estimates per robot.
        match_m: Largest centre distance of a match.

    Returns:
        For each robot (empty arrays for inactive ones): ``(pairs (M, 2) [estimate, robot],
        position errors (M,), velocity errors (M,))``.
    """
    out = []
    for i in range(len(positions)):
        k = int(counts[i]) if active[i] else 0
        others = np.flatnonzero(active & (np.arange(len(positions)) != i))
        if k == 0 or len(others) == 0:
            out.append((np.zeros((0, 2), dtype=np.int64), np.zeros(0), np.zeros(0)))
            continue
        est = positions[i] + table[i, :k, :2]
        gaps = np.linalg.norm(est[:, None, :] - positions[None, others, :], axis=2)
        pairs, pos_err, vel_err = [], [], []
        used_e, used_r = np.zeros(k, dtype=bool), np.zeros(len(others), dtype=bool)
        for flat in np.argsort(gaps, axis=None, kind="stable"):
            e, r = divmod(int(flat), len(others))
            if gaps[e, r] > match_m:
                break
            if used_e[e] or used_r[r]:
                continue
            used_e[e] = used_r[r] = True
            j = others[r]
            pairs.append((e, j))
            pos_err.append(gaps[e, r])
            vel_err.append(float(np.linalg.norm(table[i, e, 2:4] - velocities[j])))
        out.append(
            (np.array(pairs, dtype=np.int64).reshape(-1, 2), np.array(pos_err), np.array(vel_err))
        )
    return out


class EstimationQuality:
    """Accumulates recall, matched errors and ghosts over the steps of one or more episodes.

    Args:
        walls: ``(W, 2, 2)`` known walls (for line of sight).
        recall_range_m: True neighbours whose centre is within this distance count for recall.
        match_m: Largest centre distance of a match.
    """

    def __init__(
        self, walls: np.ndarray | None = None, recall_range_m: float = 2.5, match_m: float = 0.5
    ) -> None:
        self.walls = np.zeros((0, 4)) if walls is None else np.asarray(walls).reshape(-1, 4)
        self.recall_range_m = recall_range_m
        self.match_m = match_m
        self._near = self._near_all = 0
        self._found = self._found_all = 0
        self._ghosts = 0
        self._robot_steps = 0
        self._pos_err: list[np.ndarray] = []
        self._vel_err: list[np.ndarray] = []

    def reset_walls(self, walls: np.ndarray) -> None:
        """Use another wall map from now on (a new episode's)."""
        self.walls = np.asarray(walls).reshape(-1, 4)

    def update(
        self,
        positions: np.ndarray,
        velocities: np.ndarray,
        active: np.ndarray,
        table: np.ndarray,
        counts: np.ndarray,
    ) -> None:
        """Score one step (arguments as :func:`match_step`)."""
        matches = match_step(positions, velocities, active, table, counts, self.match_m)
        for i, (pairs, pos_err, vel_err) in enumerate(matches):
            if not active[i]:
                continue
            self._robot_steps += 1
            gaps = np.linalg.norm(positions - positions[i], axis=1)
            near = active & (gaps <= self.recall_range_m)
            near[i] = False
            self._near_all += int(near.sum())
            self._found_all += int(near[pairs[:, 1]].sum())
            for j in np.flatnonzero(near):
                if segments_cross(positions[i], positions[j], self.walls):
                    near[j] = False
            self._near += int(near.sum())
            self._found += int(near[pairs[:, 1]].sum())
            self._ghosts += int(counts[i]) - len(pairs)
            self._pos_err.append(pos_err)
            self._vel_err.append(vel_err)

    def summary(self) -> dict[str, float]:
        """Recall, median and p90 errors of matched estimates, ghosts per robot-step."""
        pos = np.concatenate(self._pos_err) if self._pos_err else np.zeros(0)
        vel = np.concatenate(self._vel_err) if self._vel_err else np.zeros(0)

        def pct(values: np.ndarray, q: float) -> float:
            return float(np.percentile(values, q)) if len(values) else float("nan")

        return {
            "recall_2p5m": self._found / self._near if self._near else float("nan"),
            "recall_2p5m_all": self._found_all / self._near_all if self._near_all else float("nan"),
            "position_error_median_m": pct(pos, 50),
            "position_error_p90_m": pct(pos, 90),
            "velocity_error_median_mps": pct(vel, 50),
            "velocity_error_p90_mps": pct(vel, 90),
            "ghosts_per_robot_step": self._ghosts / max(self._robot_steps, 1),
        }
