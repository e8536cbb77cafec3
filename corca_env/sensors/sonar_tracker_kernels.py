"""Compiled body of :class:`corca_env.sensors.sonar_tracker.SonarTracker`: one call per step.

Everything a step does (map subtraction, clustering, prediction, pairing, filter updates,
beam-to-beam transits, negative information, track upkeep and the output table) runs in
:func:`tracker_step`, so the whole estimator costs one numba dispatch. Robot ``i``'s part reads
only row ``i`` of the inputs and writes only row ``i`` of the state.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from corca_env.geometry import point_segment_m, ray_segment_hit

# indices into the packed parameter vector (built by SonarTracker from TrackerConfig)
P_DT = 0
P_RANGE_MAX = 1
P_MARGIN = 2
P_MARGIN_PER_M = 3
P_CLUSTER_GAP = 4
P_OFFSET = 5
P_SIGMA_ALONG = 6
P_SIGMA_ACROSS = 7
P_CONE_ACROSS = 8
P_ACCEL_VAR = 9
P_INIT_SPEED_VAR = 10
P_GATE_CHI2 = 11
P_GATE_MAX = 12
P_SPAWN_EXCL = 13
P_CONFIRM_HITS = 14
P_CONFIRM_WINDOW = 15
P_TENT_MISS = 16
P_COAST = 17
P_MAX_STD = 18
P_CORE = 19
P_NEG_MARGIN = 20
P_PUSH_VAR = 21
P_NEG_KILL = 22
P_MERGE = 23
P_MAX_SPEED = 24
P_RADIUS = 25
P_RADIUS_GAIN = 26
P_RADIUS_CAP = 27
P_MAX_RANGE_INFO = 28
P_NOISE_VAR = 29
P_COAST_DECAY = 30
P_COAST_ACCEL_VAR = 31
P_CLUSTER_WIDTH = 32
P_NEAR = 33
P_NEAR_COAST = 34
P_TENT_EXTRA = 35
P_VEL_DEADBAND = 36
P_GAP_PUSH = 37
P_CONE_HALF = 38
P_OVERLAP_TOL = 39
P_EDGE_ENTRY = 40
P_EDGE_EXIT = 41
P_EDGE_VAR = 42
P_EDGE_MIN_MOVE = 43
P_REPORT_COAST = 44
P_REPORT_NEAR = 45
P_NEAR_AHEAD = 46
P_AHEAD_COS = 47
P_REACH = 48
NUM_PARAMS = 49

FREE, TENTATIVE, CONFIRMED = 0, 1, 2

# columns of the packed integer track state (N, T, NUM_INTS)
I_STATUS = 0  # FREE, TENTATIVE or CONFIRMED
I_HISTORY = 1  # paired-step bit mask, newest in bit 0
I_SINCE = 2  # steps since last paired
I_NEGATIVE = 3  # consecutive contradicted unpaired steps
I_AGE = 4  # steps since birth
I_BEAMS = 5  # bit mask of the beams paired with the track on the last step
NUM_INTS = 6

# columns of the per-robot memory (N, M_RANGES + B): own pose and readings of the last step
M_X, M_Y, M_HEADING, M_VALID, M_RANGES = 0, 1, 2, 3, 4

# columns of the per-beam geometry of one robot's step (B, NUM_GEO), world frame
G_EX, G_EY, G_UX, G_UY, G_RANGE, G_MX, G_MY = 0, 1, 2, 3, 4, 5, 6
G_OLD_MX, G_OLD_MY, G_OLD_UX, G_OLD_UY, G_OLD_RANGE = 7, 8, 9, 10, 11
NUM_GEO = 12


@numba.njit(cache=True)
def _predict(x: np.ndarray, p: np.ndarray, dt: float, accel_var: float, decay: float) -> None:
    """Prediction of one track in place: position += dt * velocity, velocity *= ``decay``.

    ``decay`` 1 is the constant-velocity model; below 1 the velocity relaxes towards rest (used
    while a track coasts unseen: robots here often stop, and it bounds the drift of a memory).
    """
    x[0] += dt * x[2]
    x[1] += dt * x[3]
    x[2] *= decay
    x[3] *= decay
    for r in range(2):  # F P
        for c in range(4):
            p[r, c] += dt * p[r + 2, c]
    for c in range(4):
        p[2, c] *= decay
        p[3, c] *= decay
    for r in range(4):  # (F P) F^T
        for c in range(2):
            p[r, c] += dt * p[r, c + 2]
        p[r, 2] *= decay
        p[r, 3] *= decay
    q11, q12, q22 = accel_var * dt**4 / 4, accel_var * dt**3 / 2, accel_var * dt * dt
    for a in range(2):
        p[a, a] += q11
        p[a, a + 2] += q12
        p[a + 2, a] += q12
        p[a + 2, a + 2] += q22


@numba.njit(cache=True)
def _measurement(
    ex: np.ndarray,
    ey: np.ndarray,
    ux: np.ndarray,
    uy: np.ndarray,
    ranges: np.ndarray,
    lateral: np.ndarray,
    member: np.ndarray,
    prm: np.ndarray,
) -> tuple[float, float, float, float, float]:
    """Centre measurement ``(zx, zy, r00, r01, r11)`` of the beams in ``member``.

    The echo centroid pushed along the mean beam direction by the centre offset; covariance
    ``sigma_along`` along that direction, across it the footprint term over sqrt(beams) plus
    the cone's lateral ambiguity (``lateral``: tangent of each beam's bearing half-width) at
    the beams' ranges.
    """
    sx = sy = sux = suy = sr = 0.0
    members = 0
    for b in range(member.shape[0]):
        if member[b]:
            sx += ex[b]
            sy += ey[b]
            sux += ux[b]
            suy += uy[b]
            sr += ranges[b] * lateral[b]
            members += 1
    norm = max(math.hypot(sux, suy), 1e-12)
    ax, ay = sux / norm, suy / norm
    zx = sx / members + prm[P_OFFSET] * ax
    zy = sy / members + prm[P_OFFSET] * ay
    along_var = prm[P_SIGMA_ALONG] ** 2 + prm[P_NOISE_VAR]
    across = prm[P_SIGMA_ACROSS] / math.sqrt(members) + prm[P_CONE_ACROSS] * sr / members
    across_var = across * across
    r00 = along_var * ax * ax + across_var * ay * ay
    r01 = (along_var - across_var) * ax * ay
    r11 = along_var * ay * ay + across_var * ax * ax
    return zx, zy, r00, r01, r11


@numba.njit(cache=True)
def _beam_measurement(
    ex: np.ndarray,
    ey: np.ndarray,
    ux: np.ndarray,
    uy: np.ndarray,
    ranges: np.ndarray,
    lateral: np.ndarray,
    b: int,
    prm: np.ndarray,
) -> tuple[float, float, float, float, float]:
    """:func:`_measurement` of beam ``b`` alone, without the loop over a member mask."""
    ax, ay = ux[b], uy[b]
    norm = max(math.hypot(ax, ay), 1e-12)
    ax, ay = ax / norm, ay / norm
    zx = ex[b] + prm[P_OFFSET] * ax
    zy = ey[b] + prm[P_OFFSET] * ay
    along_var = prm[P_SIGMA_ALONG] ** 2 + prm[P_NOISE_VAR]
    across = prm[P_SIGMA_ACROSS] + prm[P_CONE_ACROSS] * ranges[b] * lateral[b]
    across_var = across * across
    r00 = along_var * ax * ax + across_var * ay * ay
    r01 = (along_var - across_var) * ax * ay
    r11 = along_var * ay * ay + across_var * ax * ax
    return zx, zy, r00, r01, r11


@numba.njit(cache=True)
def _mahalanobis(
    x: np.ndarray, p: np.ndarray, zx: float, zy: float, r00: float, r01: float, r11: float
) -> float:
    """Squared Mahalanobis distance of a position measurement from a track."""
    s00, s01, s11 = p[0, 0] + r00, p[0, 1] + r01, p[1, 1] + r11
    det = s00 * s11 - s01 * s01
    yx, yy = zx - x[0], zy - x[1]
    return (s11 * yx * yx - 2 * s01 * yx * yy + s00 * yy * yy) / det


@numba.njit(cache=True)
def _update_position(
    x: np.ndarray, p: np.ndarray, zx: float, zy: float, r00: float, r01: float, r11: float
) -> None:
    """Kalman update of one track with a 2-D position measurement of covariance ``r``."""
    s00, s01, s11 = p[0, 0] + r00, p[0, 1] + r01, p[1, 1] + r11
    det = s00 * s11 - s01 * s01
    i00, i01, i11 = s11 / det, -s01 / det, s00 / det
    yx, yy = zx - x[0], zy - x[1]
    g0 = (
        p[0, 0] * i00 + p[0, 1] * i01,
        p[1, 0] * i00 + p[1, 1] * i01,
        p[2, 0] * i00 + p[2, 1] * i01,
        p[3, 0] * i00 + p[3, 1] * i01,
    )
    g1 = (p[0, 0] * i01 + p[0, 1] * i11, p[1, 0] * i01 + p[1, 1] * i11,
          p[2, 0] * i01 + p[2, 1] * i11, p[3, 0] * i01 + p[3, 1] * i11)  # fmt: skip
    t0 = (p[0, 0], p[0, 1], p[0, 2], p[0, 3])
    t1 = (p[1, 0], p[1, 1], p[1, 2], p[1, 3])
    for r in range(4):
        x[r] += g0[r] * yx + g1[r] * yy
    for r in range(4):
        for c in range(4):
            p[r, c] -= g0[r] * t0[c] + g1[r] * t1[c]
    _symmetrize(p)


@numba.njit(cache=True)
def _update_line(x: np.ndarray, p: np.ndarray, nx: float, ny: float, z: float, var: float) -> None:
    """Kalman update with the scalar measurement ``n . position = z`` of variance ``var``."""
    hp = (nx * p[0, 0] + ny * p[1, 0], nx * p[0, 1] + ny * p[1, 1],
          nx * p[0, 2] + ny * p[1, 2], nx * p[0, 3] + ny * p[1, 3])  # fmt: skip
    s = nx * hp[0] + ny * hp[1] + var
    y = z - (nx * x[0] + ny * x[1])
    for r in range(4):
        x[r] += hp[r] / s * y
    for r in range(4):
        for c in range(4):
            p[r, c] -= hp[r] * hp[c] / s
    _symmetrize(p)


@numba.njit(cache=True)
def _symmetrize(p: np.ndarray) -> None:
    for r in range(4):
        for c in range(r + 1, 4):
            m = 0.5 * (p[r, c] + p[c, r])
            p[r, c] = m
            p[c, r] = m


@numba.njit(cache=True)
def _position_std(p: np.ndarray) -> float:
    """Square root of the largest eigenvalue of the position covariance."""
    a, b, d = p[0, 0], p[0, 1], p[1, 1]
    half_tr = 0.5 * (a + d)
    disc = math.sqrt(max(0.25 * (a - d) ** 2 + b * b, 0.0))
    return math.sqrt(max(half_tr + disc, 0.0))


@numba.njit(cache=True)
def _distinct_from_rest(p: np.ndarray, vx: float, vy: float, band: float) -> bool:
    """Whether the velocity ``(vx, vy)`` exceeds ``band`` standard deviations along itself.

    The standard deviation is the velocity covariance's along the estimate's own direction
    (``sqrt(u' P u)``, ``u`` the unit velocity), so ``|v| > band * sd`` is
    ``|v|^4 > band^2 v' P v``. Along a beam the velocity is known within a few steps, across it
    much later: a robot coming straight down a beam moves, by this test, as soon as its range
    rate shows it, while noise across the beams stays within the band.
    """
    sq = vx * vx + vy * vy
    spread = vx * vx * p[2, 2] + 2.0 * vx * vy * p[2, 3] + vy * vy * p[3, 3]
    return sq * sq > band * band * spread


@numba.njit(cache=True)
def _near(x: np.ndarray, px: float, py: float, near: float) -> bool:
    """Whether track state ``x`` lies within ``near`` of ``(px, py)``."""
    gx, gy = x[0] - px, x[1] - py
    return gx * gx + gy * gy < near * near


@numba.njit(cache=True)
def _popcount(bits: int, window: int) -> int:
    count = 0
    for k in range(window):
        count += (bits >> k) & 1
    return count


@numba.njit(cache=True)
def _beam_geometry(
    ranges: np.ndarray,
    pose: np.ndarray,
    memory: np.ndarray,
    ex: np.ndarray,
    ey: np.ndarray,
    ux: np.ndarray,
    uy: np.ndarray,
    geo: np.ndarray,
) -> None:
    """Each beam's line now and a step ago, world frame, into ``geo`` (``G_*`` columns).

    A step ago is the remembered own pose and reading (``memory``); the old line is the line
    now moved rigidly by the own motion since (one rotation for all beams). Without a memory
    (the first step) the old line is the line now and the old reading infinite.
    """
    valid = memory[M_VALID] > 0.0
    px, py = (memory[M_X], memory[M_Y]) if valid else (pose[0], pose[1])
    turn = memory[M_HEADING] - pose[2] if valid else 0.0
    dc, ds = math.cos(turn), math.sin(turn)
    for b in range(ranges.shape[0]):
        mx, my = ex[b] - ranges[b] * ux[b], ey[b] - ranges[b] * uy[b]
        geo[b, G_EX], geo[b, G_EY], geo[b, G_UX], geo[b, G_UY] = ex[b], ey[b], ux[b], uy[b]
        geo[b, G_RANGE], geo[b, G_MX], geo[b, G_MY] = ranges[b], mx, my
        rx, ry = mx - pose[0], my - pose[1]
        geo[b, G_OLD_MX] = px + dc * rx - ds * ry
        geo[b, G_OLD_MY] = py + ds * rx + dc * ry
        geo[b, G_OLD_UX] = dc * ux[b] - ds * uy[b]
        geo[b, G_OLD_UY] = ds * ux[b] + dc * uy[b]
        geo[b, G_OLD_RANGE] = memory[M_RANGES + b] if valid else math.inf


@numba.njit(cache=True)
def _side_of(mask: int, b: int, geo: np.ndarray) -> float:
    """Side of beam ``b`` on which the beams in ``mask`` lie at its range: +1 left, -1 right.

    Each beam ``k`` is taken at ``b``'s reading along its own axis, so that parallel beams
    (the two side transducers) count by their offset and diverging ones by their angle.
    0 when ``mask`` holds no beam but ``b``.
    """
    nx, ny = -geo[b, G_UY], geo[b, G_UX]
    total = 0.0
    for k in range(geo.shape[0]):
        if (mask >> k) & 1 and k != b:
            qx = geo[k, G_MX] + geo[b, G_RANGE] * geo[k, G_UX] - geo[b, G_EX]
            qy = geo[k, G_MY] + geo[b, G_RANGE] * geo[k, G_UY] - geo[b, G_EY]
            total += nx * qx + ny * qy
    return 1.0 if total > 0.0 else (-1.0 if total < 0.0 else 0.0)


@numba.njit(cache=True)
def _beam_edges(
    x: np.ndarray, p: np.ndarray, previous: int, current: int, geo: np.ndarray, prm: np.ndarray
) -> None:
    """Beam-to-beam transits of a track: its footprint's edge on a beam's line.

    The point measurement puts a robot on the axis of the beams that hit it, wherever across
    its footprint they struck; a robot sliding across a beam reads a constant range there, so
    its motion across the beams shows only when a beam starts or stops hitting it. Then the
    footprint's edge crossed that beam's line during the last step, and the centre lies half
    a footprint from it: on the side it came from when the beam joins the track
    (``P_EDGE_ENTRY``), past the beam on the side it went when a beam that hit it now passes
    it by (``P_EDGE_EXIT``). Each is a scalar update across the beam; two of them a known time
    apart give the velocity across the beams, which the point measurement never sees.

    The side is that of the track's other beams where there are any; otherwise the way the
    robot moved relative to the beam in the step: its predicted displacement less the
    beam line's own sweep (from the remembered own pose: a turning robot sweeps its beams
    across parked ones). The edge crossed the line somewhere during that relative move, so
    the centre is placed half of it further and its variance grows by its square / 12.

    Args:
        x: Track state ``(px, py, vx, vy)`` (in place).
        p: Its covariance (in place).
        previous: Bit mask of the beams paired with the track last step.
        current: Bit mask of the beams paired with it now.
        geo: ``(B, NUM_GEO)`` beam lines now and a step ago (see :func:`_beam_geometry`).
        prm: Packed parameters.
    """
    dt = prm[P_DT]
    for b in range(geo.shape[0]):
        was, now = (previous >> b) & 1, (current >> b) & 1
        if was == now:
            continue
        ux, uy, mx, my = geo[b, G_UX], geo[b, G_UY], geo[b, G_MX], geo[b, G_MY]
        nx, ny = -uy, ux  # left of the beam
        along = (x[0] - mx) * ux + (x[1] - my) * uy
        if along <= 0.0:
            continue
        # the track's move across the beam line in the last step, relative to the line
        ox, oy = geo[b, G_OLD_MX] + along * geo[b, G_OLD_UX], geo[b, G_OLD_MY] + along * geo[
            b, G_OLD_UY]  # fmt: skip
        rel = dt * (x[2] * nx + x[3] * ny) - (
            (mx + along * ux - ox) * nx + (my + along * uy - oy) * ny
        )
        if now:  # joined: genuine if the beam passed this robot by a step ago
            old_along = (x[0] - dt * x[2] - geo[b, G_OLD_MX]) * geo[b, G_OLD_UX] + (
                x[1] - dt * x[3] - geo[b, G_OLD_MY]) * geo[b, G_OLD_UY]  # fmt: skip
            if geo[b, G_OLD_RANGE] <= old_along:
                continue
            side = _side_of(previous, b, geo)
            if side == 0.0 and abs(rel) > prm[P_EDGE_MIN_MOVE]:
                side = -1.0 if rel > 0.0 else 1.0  # it came from where it moved away from
            offset = prm[P_EDGE_ENTRY] - 0.5 * abs(rel)
        else:  # left: genuine if the beam now passes the robot by (not a nearer object)
            if geo[b, G_RANGE] >= prm[P_RANGE_MAX] - 1e-9 and prm[P_MAX_RANGE_INFO] == 0.0:
                continue
            if geo[b, G_RANGE] <= along:
                continue
            side = _side_of(current, b, geo)
            if side == 0.0 and abs(rel) > prm[P_EDGE_MIN_MOVE]:
                side = 1.0 if rel > 0.0 else -1.0
            offset = prm[P_EDGE_EXIT] + 0.5 * abs(rel)
        if side == 0.0:
            continue
        var = prm[P_EDGE_VAR] + rel * rel / 12.0
        _update_line(x, p, nx, ny, mx * nx + my * ny + side * offset, var)


@numba.njit(cache=True)
def _cone_bearings(
    ranges: np.ndarray,
    axis_angles: np.ndarray,
    prm: np.ndarray,
    offset: np.ndarray,
    lateral: np.ndarray,
) -> None:
    """Each beam's bearing interval within its cone, narrowed by the ring neighbours' cones.

    A ring neighbour whose cone overlaps this one (headings apart by less than the opening)
    and that reads the same range (within ``P_OVERLAP_TOL``) most likely sees the same object:
    it lies in the overlap. One that reads longer sees nothing there: the object lies outside
    the overlap. One that reads shorter (or a max-range reading under dropout) tells nothing.
    Writes the interval's centre relative to the axis (``offset``) and the tangent of its
    half-width (``lateral``); 0 and 0 for ``single_ray``.
    """
    beams = ranges.shape[0]
    half, tol = prm[P_CONE_HALF], prm[P_OVERLAP_TOL]
    for b in range(beams):
        lo, hi = -half, half
        if half > 0.0 and tol > 0.0:
            same = 0
            for step in (-1, 1):
                nb = (b + step) % beams
                gap = (axis_angles[nb] - axis_angles[b] + math.pi) % (2.0 * math.pi) - math.pi
                if gap == 0.0 or abs(gap) >= 2.0 * half:
                    continue
                if ranges[nb] >= prm[P_RANGE_MAX] - 1e-9 and prm[P_MAX_RANGE_INFO] == 0.0:
                    continue
                if abs(ranges[nb] - ranges[b]) < tol:
                    same += 1
                    if gap > 0.0:
                        lo = max(lo, gap - half)
                    else:
                        hi = min(hi, gap + half)
                elif ranges[nb] > ranges[b]:
                    if gap > 0.0:
                        hi = min(hi, gap - half)
                    else:
                        lo = max(lo, gap + half)
            if same == 2 or lo >= hi:
                lo, hi = -half, half  # spans both overlaps (a wide face), or inconsistent
        offset[b] = 0.5 * (lo + hi)
        lateral[b] = math.tan(0.5 * (hi - lo))


@numba.njit(cache=True)
def tracker_step(
    ranges: np.ndarray,
    poses: np.ndarray,
    active: np.ndarray,
    geometry: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    state: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    out: tuple[np.ndarray, np.ndarray],
) -> int:
    """Advance every robot's tracks by one step and write the neighbour table.

    Args:
        ranges: ``(N, B)`` sonar readings.
        poses: ``(N, 3)`` own poses ``(x, y, heading)``.
        active: ``(N,)`` robots that sense this step (the others' tracks are cleared).
        geometry: What a step never changes, a plain tuple (numba types it in C):
            ``rays_body`` ``(B * k, 5)`` body-frame rays ``(x, y, direction, cos, sin)``,
            transducer-major; ``axes_body`` ``(B, 5)`` transducer positions and headings
            ``(x, y, heading, cos, sin)``; ``walls`` ``(W, 4)`` known wall segments; ``prm`` the
            packed parameters (``P_*`` indices).
        state: The tracks, updated in place: ``x`` ``(N, T, 4)`` states ``(px, py, vx, vy)``,
            world frame; ``p`` ``(N, T, 4, 4)`` covariances; ``ints`` ``(N, T, NUM_INTS)``
            integer state (``I_*`` columns: status, paired history, steps unpaired,
            contradicted steps, age, last paired beams); ``memory`` ``(N, M_RANGES + B)`` each
            robot's own pose and readings of its last step and whether they are valid (``M_*``
            columns): the beam-to-beam transits need where each beam was a step ago.
        out: ``(table (N, T, 5), counts (N,))``, written: confirmed tracks and tentative ones
            nearer than ``P_NEAR`` (``P_NEAR_AHEAD`` within the sector ahead, ``P_AHEAD_COS``),
            nearest first, zero past each robot's count.

    Returns:
        The largest count, at least 1 (the table's useful width).
    """
    rays_body, axes_body, walls, prm = geometry
    state_x, state_p, ints, memory = state
    table, counts = out
    n, beams = ranges.shape
    slots = state_x.shape[1]
    status = ints[:, :, I_STATUS]
    history = ints[:, :, I_HISTORY]
    since = ints[:, :, I_SINCE]
    negative = ints[:, :, I_NEGATIVE]
    age = ints[:, :, I_AGE]
    rays = rays_body.shape[0]
    per = rays // beams
    ray_mounts, ray_c, ray_s = rays_body[:, :2], rays_body[:, 3], rays_body[:, 4]
    axis_mounts, axis_angles = axes_body[:, :2], axes_body[:, 2]
    axis_c, axis_s = axes_body[:, 3], axes_body[:, 4]
    geo = np.zeros((beams, NUM_GEO))
    dt, range_max = prm[P_DT], prm[P_RANGE_MAX]
    core = prm[P_CORE]
    window = int(prm[P_CONFIRM_WINDOW])
    table[:] = 0.0
    ox, oy, dx, dy = np.empty(rays), np.empty(rays), np.empty(rays), np.empty(rays)
    echo = np.zeros(beams, dtype=np.bool_)
    ex, ey = np.empty(beams), np.empty(beams)
    lat, offset = np.zeros(beams), np.zeros(beams)  # stay zero for the single ray
    ux, uy = np.empty(beams), np.empty(beams)
    cz = np.empty((beams, 2))
    cr = np.empty((beams, 3))
    cluster_of = np.empty(beams, dtype=np.int64)
    owner = np.empty(beams, dtype=np.int64)
    member = np.zeros(beams, dtype=np.bool_)
    free_echo = np.zeros(beams, dtype=np.bool_)
    paired = np.empty(slots, dtype=np.bool_)
    masks = np.zeros(slots, dtype=np.int64)
    wall_gap = np.empty(walls.shape[0])
    reach = prm[P_REACH]
    order = np.empty(slots, dtype=np.int64)
    dist = np.empty(slots)
    cones = prm[P_CONE_HALF] > 0.0
    width = 1
    for i in range(n):
        counts[i] = 0
        if not active[i]:
            status[i, :] = FREE
            memory[i, M_VALID] = 0.0
            continue
        c, s = math.cos(poses[i, 2]), math.sin(poses[i, 2])
        # ---- map subtraction: the walls' reading of every transducer, echoes nearer than it
        for r in range(rays):
            ox[r] = poses[i, 0] + c * ray_mounts[r, 0] - s * ray_mounts[r, 1]
            oy[r] = poses[i, 1] + s * ray_mounts[r, 0] + c * ray_mounts[r, 1]
            dx[r] = c * ray_c[r] - s * ray_s[r]
            dy[r] = s * ray_c[r] + c * ray_s[r]
        for w in range(walls.shape[0]):
            ax, ay, bx, by = walls[w, 0], walls[w, 1], walls[w, 2], walls[w, 3]
            wall_gap[w] = point_segment_m(poses[i, 0], poses[i, 1], ax, ay, bx, by)
        for b in range(beams):
            # an echo needs every ray's wall return beyond reading + margin: cast each ray only
            # that far and stop at the first wall inside it (most beams see a wall: one ray)
            reading = ranges[i, b]
            limit = reading + prm[P_MARGIN] + prm[P_MARGIN_PER_M] * reading
            echo[b] = reading < range_max - 1e-9 and limit < range_max
            r = b * per
            while echo[b] and r < (b + 1) * per:
                for w in range(walls.shape[0]):
                    if wall_gap[w] > limit + reach:
                        continue  # no point of it within the limit of any ray origin
                    if ray_segment_hit(ox[r], oy[r], dx[r], dy[r], walls[w], limit) < limit:
                        echo[b] = False
                        break
                r += 1
            mx = poses[i, 0] + c * axis_mounts[b, 0] - s * axis_mounts[b, 1]
            my = poses[i, 1] + s * axis_mounts[b, 0] + c * axis_mounts[b, 1]
            ux[b] = c * axis_c[b] - s * axis_s[b]
            uy[b] = s * axis_c[b] + c * axis_s[b]
            ex[b] = mx + reading * ux[b]
            ey[b] = my + reading * uy[b]
        # ---- cone bearings: where the echo lies within the cone, from the ring neighbours
        if cones:
            _cone_bearings(ranges[i], axis_angles, prm, offset, lat)
        for b in range(beams):
            if offset[b] != 0.0:
                co, so = math.cos(offset[b]), math.sin(offset[b])
                vx, vy = ux[b] * co - uy[b] * so, ux[b] * so + uy[b] * co
                ex[b] += ranges[i, b] * (vx - ux[b])
                ey[b] += ranges[i, b] * (vy - uy[b])
                ux[b], uy[b] = vx, vy
        edges = prm[P_EDGE_VAR] > 0.0
        if edges:
            _beam_geometry(ranges[i], poses[i], memory[i], ex, ey, ux, uy, geo)
        # ---- predict; each echo beam joins the track it fits best (Mahalanobis, gated)
        for t in range(slots):
            paired[t] = False
            if status[i, t] != FREE:
                if since[i, t] == 0:
                    _predict(state_x[i, t], state_p[i, t], dt, prm[P_ACCEL_VAR], 1.0)
                else:
                    _predict(
                        state_x[i, t], state_p[i, t], dt, prm[P_COAST_ACCEL_VAR],
                        prm[P_COAST_DECAY],
                    )  # fmt: skip
        for b in range(beams):
            owner[b] = -1
            if not echo[b]:
                continue
            zx, zy, r00, r01, r11 = _beam_measurement(ex, ey, ux, uy, ranges[i], lat, b, prm)
            best_d2 = prm[P_GATE_CHI2]
            for t in range(slots):
                if status[i, t] == FREE:
                    continue
                gx, gy = zx - state_x[i, t, 0], zy - state_x[i, t, 1]
                if gx * gx + gy * gy > prm[P_GATE_MAX] ** 2:
                    continue
                d2 = _mahalanobis(state_x[i, t], state_p[i, t], zx, zy, r00, r01, r11)
                if d2 < best_d2:
                    best_d2, owner[b] = d2, t
        for t in range(slots):  # a track's beams are one measurement: its echo centroid
            if status[i, t] == FREE:
                continue
            any_beam = False
            for b in range(beams):
                member[b] = owner[b] == t
                any_beam = any_beam or member[b]
            if not any_beam:
                continue
            paired[t] = True
            zx, zy, r00, r01, r11 = _measurement(ex, ey, ux, uy, ranges[i], lat, member, prm)
            _update_position(state_x[i, t], state_p[i, t], zx, zy, r00, r01, r11)
        masks[:] = 0
        for b in range(beams):
            if owner[b] >= 0:
                masks[owner[b]] |= 1 << b
        for t in range(slots):  # transits: beams that joined or left a track since last step
            previous = ints[i, t, I_BEAMS]
            if edges and status[i, t] != FREE and previous != masks[t]:
                _beam_edges(state_x[i, t], state_p[i, t], previous, masks[t], geo, prm)
            ints[i, t, I_BEAMS] = masks[t]
        # ---- the remaining echoes: clusters of ring-adjacent beams with close echo points,
        # no wider than a footprint, each a candidate new track
        for b in range(beams):
            free_echo[b] = echo[b] and owner[b] < 0
        start = -1
        for b in range(beams):
            prev = (b - 1) % beams
            linked = (
                free_echo[prev]
                and math.hypot(ex[b] - ex[prev], ey[b] - ey[prev]) < prm[P_CLUSTER_GAP]
            )
            if free_echo[b] and not linked:
                start = b
                break
        clusters = 0
        if start < 0 and free_echo[0]:
            start = 0  # every beam echoes and all are linked: one ring-wide cluster
        first = 0
        if start >= 0:
            for k in range(beams):
                b = (start + k) % beams
                cluster_of[b] = -1
                if not free_echo[b]:
                    continue
                prev = (b - 1) % beams
                if (
                    k > 0
                    and free_echo[prev]
                    and math.hypot(ex[b] - ex[prev], ey[b] - ey[prev]) < prm[P_CLUSTER_GAP]
                    and math.hypot(ex[b] - ex[first], ey[b] - ey[first]) < prm[P_CLUSTER_WIDTH]
                ):
                    cluster_of[b] = cluster_of[prev]
                else:
                    cluster_of[b] = clusters
                    first = b
                    clusters += 1
        for k in range(clusters):
            for b in range(beams):
                member[b] = free_echo[b] and cluster_of[b] == k
            cz[k, 0], cz[k, 1], cr[k, 0], cr[k, 1], cr[k, 2] = _measurement(
                ex, ey, ux, uy, ranges[i], lat, member, prm
            )
        # ---- negative information: a beam through a track's core that reads longer
        for t in range(slots):
            if status[i, t] == FREE:
                continue
            # a near confirmed track that no beam sees is pushed into the beam gaps, where a
            # hidden robot must be, instead of being deleted for the free beam
            push = paired[t] or (
                status[i, t] == CONFIRMED
                and _near(state_x[i, t], poses[i, 0], poses[i, 1], prm[P_GAP_PUSH])
            )
            contradicted = False
            for r in range(rays):
                reading = ranges[i, r // per]
                if reading >= range_max - 1e-9 and prm[P_MAX_RANGE_INFO] == 0.0:
                    continue  # with dropout a max-range reading proves nothing
                qx, qy = state_x[i, t, 0] - ox[r], state_x[i, t, 1] - oy[r]
                along = qx * dx[r] + qy * dy[r]
                lateral = qx * dy[r] - qy * dx[r]
                if along <= 0.0 or abs(lateral) >= core:
                    continue
                entry = along - math.sqrt(core * core - lateral * lateral)
                if entry >= reading - prm[P_NEG_MARGIN]:
                    continue
                contradicted = True
                if push:  # push the disc out of the free beam
                    sign = 1.0 if lateral >= 0.0 else -1.0
                    nx, ny = sign * dy[r], -sign * dx[r]
                    _update_line(
                        state_x[i, t], state_p[i, t], nx, ny, ox[r] * nx + oy[r] * ny + core,
                        prm[P_PUSH_VAR],
                    )  # fmt: skip
            if push:
                negative[i, t] = 0
            elif contradicted:
                negative[i, t] += 1
            else:
                negative[i, t] = 0
        # ---- upkeep: histories, confirmation, deletion
        for t in range(slots):
            if status[i, t] == FREE:
                continue
            age[i, t] += 1
            history[i, t] = (history[i, t] << 1) | (1 if paired[t] else 0)
            since[i, t] = 0 if paired[t] else since[i, t] + 1
            speed = math.hypot(state_x[i, t, 2], state_x[i, t, 3])
            if speed > prm[P_MAX_SPEED]:
                state_x[i, t, 2] *= prm[P_MAX_SPEED] / speed
                state_x[i, t, 3] *= prm[P_MAX_SPEED] / speed
            if status[i, t] == TENTATIVE:
                if negative[i, t] > 0 or since[i, t] > prm[P_TENT_MISS]:
                    status[i, t] = FREE
                    continue
                if _popcount(history[i, t], window) >= prm[P_CONFIRM_HITS]:
                    status[i, t] = CONFIRMED
            elif (
                negative[i, t] >= prm[P_NEG_KILL]
                or since[i, t]
                > max(
                    prm[P_COAST],
                    prm[P_NEAR_COAST]
                    if _near(state_x[i, t], poses[i, 0], poses[i, 1], prm[P_NEAR])
                    else 0.0,
                )
                or _position_std(state_p[i, t]) > prm[P_MAX_STD]
            ):
                status[i, t] = FREE
                continue
            ddx, ddy = state_x[i, t, 0] - poses[i, 0], state_x[i, t, 1] - poses[i, 1]
            if ddx * ddx + ddy * ddy < core * core:
                status[i, t] = FREE  # inside the own footprint: impossible
        for t in range(slots):  # merge duplicates: keep the confirmed, then the older
            if status[i, t] == FREE:
                continue
            for u in range(t + 1, slots):
                if status[i, u] == FREE:
                    continue
                gx, gy = state_x[i, t, 0] - state_x[i, u, 0], state_x[i, t, 1] - state_x[i, u, 1]
                if gx * gx + gy * gy >= prm[P_MERGE] ** 2:
                    continue
                keep_t = status[i, t] > status[i, u] or (
                    status[i, t] == status[i, u] and age[i, t] >= age[i, u]
                )
                status[i, u if keep_t else t] = FREE
                if not keep_t:
                    break
        # ---- births from unpaired clusters away from every track
        for k in range(clusters):
            near = False
            for t in range(slots):
                if status[i, t] == FREE:
                    continue
                gx, gy = cz[k, 0] - state_x[i, t, 0], cz[k, 1] - state_x[i, t, 1]
                if gx * gx + gy * gy < prm[P_SPAWN_EXCL] ** 2:
                    near = True
                    break
            if near:
                continue
            for t in range(slots):
                if status[i, t] == FREE:
                    status[i, t] = TENTATIVE
                    state_x[i, t, 0], state_x[i, t, 1] = cz[k, 0], cz[k, 1]
                    state_x[i, t, 2] = state_x[i, t, 3] = 0.0
                    state_p[i, t, :, :] = 0.0
                    state_p[i, t, 0, 0], state_p[i, t, 0, 1] = cr[k, 0], cr[k, 1]
                    state_p[i, t, 1, 0], state_p[i, t, 1, 1] = cr[k, 1], cr[k, 2]
                    state_p[i, t, 2, 2] = state_p[i, t, 3, 3] = prm[P_INIT_SPEED_VAR]
                    history[i, t], since[i, t], negative[i, t], age[i, t] = 1, 0, 0, 0
                    ints[i, t, I_BEAMS] = 0
                    for b in range(beams):
                        if free_echo[b] and cluster_of[b] == k:
                            ints[i, t, I_BEAMS] |= 1 << b
                    if prm[P_CONFIRM_HITS] <= 1:
                        status[i, t] = CONFIRMED
                    break
        # ---- output: confirmed tracks and near tentative ones, nearest first
        k = 0
        for t in range(slots):
            if status[i, t] == FREE:
                continue
            d = math.hypot(state_x[i, t, 0] - poses[i, 0], state_x[i, t, 1] - poses[i, 1])
            if status[i, t] == TENTATIVE and d >= prm[P_NEAR]:
                ahead = (state_x[i, t, 0] - poses[i, 0]) * c + (state_x[i, t, 1] - poses[i, 1]) * s
                if d >= prm[P_NEAR_AHEAD] or ahead < d * prm[P_AHEAD_COS]:
                    continue
            if since[i, t] > prm[P_REPORT_COAST] and d >= prm[P_REPORT_NEAR]:
                continue  # kept for re-pairing, not reported: its memory has gone stale
            slot = k
            while slot > 0 and dist[slot - 1] > d:
                dist[slot] = dist[slot - 1]
                order[slot] = order[slot - 1]
                slot -= 1
            dist[slot] = d
            order[slot] = t
            k += 1
        counts[i] = k
        width = max(width, k)
        memory[i, M_X], memory[i, M_Y], memory[i, M_HEADING] = poses[i, 0], poses[i, 1], poses[i, 2]
        memory[i, M_RANGES : M_RANGES + beams] = ranges[i]
        memory[i, M_VALID] = 1.0
        for slot in range(k):
            t = order[slot]
            table[i, slot, 0] = state_x[i, t, 0] - poses[i, 0]
            table[i, slot, 1] = state_x[i, t, 1] - poses[i, 1]
            # a velocity within the deadband (x its standard deviation) of rest reads as rest
            vel_x, vel_y = state_x[i, t, 2], state_x[i, t, 3]
            moving = _distinct_from_rest(state_p[i, t], vel_x, vel_y, prm[P_VEL_DEADBAND])
            table[i, slot, 2] = vel_x if moving else 0.0
            table[i, slot, 3] = vel_y if moving else 0.0
            inflation = min(prm[P_RADIUS_GAIN] * _position_std(state_p[i, t]), prm[P_RADIUS_CAP])
            if status[i, t] == TENTATIVE:
                inflation += prm[P_TENT_EXTRA]
            table[i, slot, 4] = prm[P_RADIUS] + inflation
    return width
