"""Sonar-only neighbour estimation: each robot tracks the others from its own 16 sonar ranges.

The output is the same table as the exact perception (:mod:`corca_env.sensors.neighbors`):
rows ``(rel_px, rel_py, vx, vy, radius)``, world frame, nearest first, so ORCA and C-ORCA run on
it unchanged. A robot's estimate uses only its own readings, its own pose, the known walls, the
known transducer geometry and the known Pioneer footprint; never another robot's state.

Pipeline per robot and step (compiled in :mod:`corca_env.sensors.sonar_tracker_kernels`):

1. Map subtraction: each transducer's rays are cast against the known walls alone (the same
   rays the sonar casts, nearest return), and a reading is a robot echo when it is shorter than
   that by a range-dependent margin.
2. Ring-adjacent echoes whose echo points are close form a cluster; its measurement is the
   echo centroid pushed along the mean beam direction by the measured median depth of a
   Pioneer's centre of rotation behind the struck face.
3. A constant-velocity Kalman filter per track (world frame), with anisotropic measurement
   noise (small along the beam; across the beam the footprint's width, plus range times the
   cone's half-width for ``cone``), greedy Mahalanobis pairing, M-of-N confirmation.
4. Beam-to-beam transits (``single_ray``): a beam that starts or stops hitting a track has
   just been crossed by its footprint's edge, which fixes the centre across the beam (half a
   footprint from the beam's line) and, two such events apart, the velocity across the beams
   that the point measurement never sees. The side comes from the track's other beams or from
   its move relative to the beam's own sweep (the tracker remembers each robot's last own pose
   and readings for that).
5. Negative information: a beam that crosses a track's core disc (the footprint's inscribed
   disc, which any beam through it must echo off) yet reads longer contradicts the track. An
   unpaired track contradicted on consecutive steps is deleted (ghosts die); a paired one is
   pushed out of the free beam by a one-dimensional update, which sharpens its lateral
   position where the beams are sparse.
6. Confirmed tracks are reported with the robot radius inflated by their position standard
   deviation (largest axis, capped); one unseen for more than a few steps only while it is
   near (a stale memory farther away is kept for re-pairing, not reported).

Deterministic (no random draws). Own velocity and turn rate are accepted for interface
stability but not needed: with the exact own pose every step, tracking in the world frame
needs no ego-motion compensation, and the beams' sweep between steps comes from the remembered
last pose.
"""

from __future__ import annotations

import math

import numpy as np

from corca_env.config import SonarConfig, TrackerConfig
from corca_env.sensors import sonar_tracker_kernels as kernels
from corca_env.sensors.sonar import HEADINGS_DEG, MOUNTS_BODY_M, NUM_TRANSDUCERS, ray_pattern


def inscribed_radius(corners_body: np.ndarray) -> float:
    """Radius of the largest disc about the centre of rotation inside the footprint box."""
    xs, ys = corners_body[:, 0], corners_body[:, 1]
    return float(min(-xs.min(), xs.max(), -ys.min(), ys.max()))


class SonarTracker:
    """Per-robot, stateful estimator of the neighbour table from each robot's own sonar.

    The state is batched over robots, but row ``i`` depends only on robot ``i``'s inputs.

    Args:
        tracker: Estimator parameters.
        sonar: The sonar model the readings come from (rays, range limit, noise, dropout).
        radius_m: Bounding-disc radius of every robot (reported radius before inflation).
        corners_body: ``(4, 2)`` footprint corners in the body frame.
        walls: ``(W, 2, 2)`` known wall segments.
        num_robots: Number of robots ``N``.
        dt_s: Control step between updates.
    """

    def __init__(
        self,
        tracker: TrackerConfig,
        sonar: SonarConfig,
        radius_m: float,
        corners_body: np.ndarray,
        walls: np.ndarray,
        num_robots: int,
        dt_s: float,
    ) -> None:
        self.tracker = tracker
        self.sonar = sonar
        self.num_robots = num_robots
        mounts, angles = ray_pattern(sonar)
        headings = np.radians(HEADINGS_DEG)
        rays = np.column_stack((mounts, angles, np.cos(angles), np.sin(angles)))
        axes = np.column_stack((MOUNTS_BODY_M, headings, np.cos(headings), np.sin(headings)))
        walls_flat = np.ascontiguousarray(np.asarray(walls, dtype=np.float64).reshape(-1, 4))
        core = max(inscribed_radius(np.asarray(corners_body)) - tracker.negative_core_shrink_m, 0.0)
        cone_half = math.radians(sonar.cone_fov_deg) / 2 if sonar.model == "cone" else 0.0
        noise = sonar.noise_std_m
        prm = np.zeros(kernels.NUM_PARAMS)
        prm[kernels.P_DT] = dt_s
        prm[kernels.P_RANGE_MAX] = sonar.range_max_m
        prm[kernels.P_MARGIN] = tracker.wall_margin_m + 3.0 * noise
        prm[kernels.P_MARGIN_PER_M] = tracker.wall_margin_per_m
        prm[kernels.P_CLUSTER_GAP] = tracker.cluster_gap_m
        prm[kernels.P_CLUSTER_WIDTH] = tracker.cluster_width_m
        prm[kernels.P_OFFSET] = tracker.center_offset_m
        prm[kernels.P_SIGMA_ALONG] = tracker.sigma_along_m
        transits = sonar.model == "single_ray" and tracker.edge_std_m > 0
        prm[kernels.P_SIGMA_ACROSS] = (
            tracker.transit_sigma_across_m if transits else tracker.sigma_across_m
        )
        prm[kernels.P_CONE_ACROSS] = tracker.cone_across_gain
        prm[kernels.P_CONE_HALF] = cone_half
        prm[kernels.P_OVERLAP_TOL] = tracker.cone_overlap_tol_m
        prm[kernels.P_ACCEL_VAR] = tracker.accel_std_mps2**2
        prm[kernels.P_INIT_SPEED_VAR] = tracker.init_speed_std_mps**2
        prm[kernels.P_GATE_CHI2] = tracker.gate_chi2
        prm[kernels.P_GATE_MAX] = tracker.gate_max_m
        prm[kernels.P_SPAWN_EXCL] = tracker.spawn_exclusion_m
        prm[kernels.P_CONFIRM_HITS] = tracker.confirm_hits
        prm[kernels.P_CONFIRM_WINDOW] = tracker.confirm_window
        prm[kernels.P_TENT_MISS] = tracker.tentative_max_miss_steps
        prm[kernels.P_COAST] = tracker.coast_max_steps
        prm[kernels.P_MAX_STD] = tracker.max_position_std_m
        prm[kernels.P_CORE] = core
        prm[kernels.P_NEG_MARGIN] = tracker.negative_margin_m + 3.0 * noise
        prm[kernels.P_PUSH_VAR] = tracker.push_std_m**2
        prm[kernels.P_NEG_KILL] = tracker.negative_kill_steps
        prm[kernels.P_MERGE] = tracker.merge_m
        prm[kernels.P_MAX_SPEED] = tracker.max_speed_mps
        prm[kernels.P_RADIUS] = radius_m
        prm[kernels.P_RADIUS_GAIN] = tracker.radius_std_gain
        prm[kernels.P_RADIUS_CAP] = tracker.radius_inflation_max_m
        prm[kernels.P_MAX_RANGE_INFO] = 1.0 if sonar.dropout_prob == 0 else 0.0
        prm[kernels.P_NOISE_VAR] = noise * noise
        prm[kernels.P_COAST_DECAY] = math.exp(-dt_s / tracker.coast_speed_decay_s)
        prm[kernels.P_COAST_ACCEL_VAR] = tracker.coast_accel_std_mps2**2
        prm[kernels.P_NEAR] = tracker.near_m
        prm[kernels.P_NEAR_AHEAD] = tracker.near_ahead_m
        prm[kernels.P_AHEAD_COS] = math.cos(math.radians(tracker.ahead_half_angle_deg))
        prm[kernels.P_NEAR_COAST] = tracker.near_coast_max_steps
        prm[kernels.P_TENT_EXTRA] = tracker.tentative_inflation_m
        prm[kernels.P_VEL_DEADBAND] = tracker.velocity_deadband_std
        prm[kernels.P_GAP_PUSH] = tracker.gap_push_m
        prm[kernels.P_EDGE_ENTRY] = tracker.edge_entry_m
        prm[kernels.P_EDGE_EXIT] = tracker.edge_exit_m
        prm[kernels.P_EDGE_VAR] = tracker.edge_std_m**2 if transits else 0.0
        prm[kernels.P_EDGE_MIN_MOVE] = tracker.edge_min_move_m
        prm[kernels.P_REPORT_COAST] = tracker.report_coast_max_steps
        prm[kernels.P_REPORT_NEAR] = tracker.report_coast_near_m
        prm[kernels.P_REACH] = float(np.hypot(mounts[:, 0], mounts[:, 1]).max())
        self._geometry = (
            np.ascontiguousarray(rays, dtype=np.float64),
            np.ascontiguousarray(axes, dtype=np.float64),
            walls_flat,
            prm,
        )
        slots = tracker.max_tracks
        self._x = np.zeros((num_robots, slots, 4))
        self._p = np.zeros((num_robots, slots, 4, 4))
        self._ints = np.zeros((num_robots, slots, kernels.NUM_INTS), dtype=np.int64)
        self._status = self._ints[:, :, kernels.I_STATUS]  # views, for reading
        self._since = self._ints[:, :, kernels.I_SINCE]
        self._memory = np.zeros((num_robots, kernels.M_RANGES + NUM_TRANSDUCERS))
        self._state = (self._x, self._p, self._ints, self._memory)

    def reset(self) -> None:
        """Forget every track (a new episode)."""
        self._status[:] = kernels.FREE
        self._memory[:, kernels.M_VALID] = 0.0

    def update(
        self,
        sonar_ranges_m: np.ndarray,
        poses: np.ndarray,
        velocities: np.ndarray,
        active: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Fold in one step of readings; return the perceived neighbours.

        Args:
            sonar_ranges_m: ``(N, 16)`` each robot's readings, ring order.
            poses: ``(N, 3)`` each robot's own pose ``(x, y, heading)``.
            velocities: ``(N, 2)`` own velocities (unused, see the module docstring).
            active: ``(N,)`` robots that take part; inactive robots' tracks are dropped.

        Returns:
            ``(table, counts)``: ``(N, K, 5)`` rows ``(rel_px, rel_py, vx, vy, radius)`` of the
            confirmed tracks, world frame, nearest first, zero past ``counts`` (``K`` the largest
            count, at least 1); ``counts`` ``(N,)``.
        """
        n = self.num_robots
        ranges = np.ascontiguousarray(sonar_ranges_m, dtype=np.float64)
        pose_rows = np.ascontiguousarray(poses, dtype=np.float64)
        if ranges.shape != (n, NUM_TRANSDUCERS) or pose_rows.shape != (n, 3):
            raise ValueError(
                f"expected sonar ranges ({n}, {NUM_TRANSDUCERS}) and poses ({n}, 3), got "
                f"{ranges.shape} and {pose_rows.shape}"
            )
        del velocities
        table = np.empty((*self._x.shape[:2], 5))
        counts = np.empty(n, dtype=np.int64)
        width = kernels.tracker_step(
            ranges, pose_rows, np.ascontiguousarray(active, dtype=np.bool_), self._geometry,
            self._state, (table, counts),
        )  # fmt: skip
        # fresh arrays every step: a caller may keep an earlier step's table
        return (table if width == table.shape[1] else table[:, :width].copy()), counts
