"""Why the sonar tracker misses neighbours, misplaces them and reports ghosts (open loop).

The teams drive on exact perception while a :class:`SonarTracker` is fed each robot's own
sonar; every step each true neighbour within 2.5 m in line of sight is classified by what the
observer's rays physically return (evaluation only: this reads the truth):

- ``visible``: some beam's first return is on that robot's footprint;
- ``occluded``: some beam would hit it, but another robot is nearer on every such beam;
- ``gap``: no beam crosses its footprint at all (it sits between the beams or behind a wall);

and, whether it was matched (the scoring's greedy 0.5 m matching). Misses of robots seen
within the last second are split by what the tracker holds near them. Position errors of
matched tracks are split into the component along the observer's line of sight (depth) and
across it; ghosts by the distance to the nearest true robot.

Usage: ``python benchmarks/sonar_tracker_diagnose.py [--seeds 2] [--duration 60]
[--scenarios crossing] [--variant single_ray] [--policies orca,corca] [--tracker JSON]``;
``--tracker '{"center_offset_m": 0.3}'`` overrides ``perception.tracker`` fields.
"""

from __future__ import annotations

import argparse
from collections import Counter
from typing import Any

import numba
import numpy as np
from json_args import json_object

import corca_env
from corca_env.geometry import footprint_edges, ray_segment_hit, segment_blocked, world_ray
from corca_env.physics.robot import footprint_corners
from corca_env.policies.team import make_team
from corca_env.sensors import sonar_tracker_kernels as kernels
from corca_env.sensors.estimation_quality import first_returns
from corca_env.sensors.sonar import NUM_TRANSDUCERS, ray_pattern
from corca_env.sensors.sonar_tracker import SonarTracker

SCENARIOS = ("antipodal_jittered", "crossing", "random_arena", "doorway")
VARIANTS: dict[str, dict[str, Any]] = {
    "single_ray": {"model": "single_ray"},
    "cone": {"model": "cone"},
}


@numba.njit(cache=True)
def _ray_hits(
    poses: np.ndarray, mounts: np.ndarray, angles: np.ndarray, walls: np.ndarray,
    corners: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Which robot each ray returns from, and which it would hit alone.

    Returns ``first (N, R)``, the robot of each ray's first return (-1: a wall or nothing), and
    ``alone (N, R, N)``, whether the ray would hit robot j before any wall if j were alone.
    """
    n, rays = poses.shape[0], mounts.shape[0]
    boxes = footprint_edges(poses, corners)
    first = np.full((n, rays), -1, dtype=np.int64)
    alone = np.zeros((n, rays, n), dtype=np.bool_)
    for i in range(n):
        c, s = np.cos(poses[i, 2]), np.sin(poses[i, 2])
        for r in range(rays):
            ox, oy, dx, dy = world_ray(poses[i], c, s, mounts[r, 0], mounts[r, 1], angles[r])
            wall = 5.0
            for w in range(walls.shape[0]):
                wall = ray_segment_hit(ox, oy, dx, dy, walls[w], wall)
            best = wall
            for j in range(n):
                if j == i:
                    continue
                hit = wall
                for e in range(4):
                    hit = ray_segment_hit(ox, oy, dx, dy, boxes[j, e], hit)
                if hit < wall:
                    alone[i, r, j] = True
                if hit < best:
                    best = hit
                    first[i, r] = j
    return first, alone


def _greedy(est: np.ndarray, truth: np.ndarray, gate: float) -> tuple[dict[int, int], list[int]]:
    """Greedy nearest-pair matching (as the scoring): ``{truth j: estimate e}``, ghosts."""
    pairs: dict[int, int] = {}
    if len(est) and len(truth):
        gaps = np.hypot(est[:, None, 0] - truth[None, :, 0], est[:, None, 1] - truth[None, :, 1])
        for flat in np.argsort(gaps, axis=None, kind="stable"):
            e, j = divmod(int(flat), len(truth))
            if gaps[e, j] > gate:
                break
            if e in pairs.values() or j in pairs:
                continue
            pairs[j] = e
    used = set(pairs.values())
    return pairs, [e for e in range(len(est)) if e not in used]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=2)
    parser.add_argument("--duration", type=float, default=60.0)
    parser.add_argument("--scenarios", default=",".join(SCENARIOS))
    parser.add_argument("--variant", default="single_ray")
    parser.add_argument("--policies", default="orca,corca")
    parser.add_argument("--tracker", default="{}", help="JSON overrides of perception.tracker")
    args = parser.parse_args()
    tracker = json_object(parser, "--tracker", args.tracker, "tracker fields")
    for scenario in args.scenarios.split(","):
        classes: Counter[str] = Counter()
        depth: list[float] = []
        across: list[float] = []
        ghost_gap: list[float] = []
        for policy in args.policies.split(","):
            for seed in range(args.seeds):
                _episode(scenario, args.variant, tracker, policy, seed, args.duration, classes,
                         (depth, across, ghost_gap))  # fmt: skip
        _report(scenario, classes, np.array(depth), np.array(across), np.array(ghost_gap))


def _episode(
    scenario: str, variant: str, tracker_fields: dict[str, Any], policy: str, seed: int,
    duration: float,
    classes: Counter[str], lists: tuple[list[float], list[float], list[float]],
) -> None:  # fmt: skip
    depth, across, ghost_gap = lists
    env = corca_env.parallel_env(
        scenario, sonar=VARIANTS[variant], perception={"tracker": tracker_fields},
        duration_s=duration,
    )  # fmt: skip
    env.reset(seed=seed)
    config = env.config
    corners = footprint_corners(config.robot)
    walls = np.ascontiguousarray(np.asarray(env.spec.walls, dtype=np.float64).reshape(-1, 4))
    tracker = SonarTracker(
        config.perception.tracker, config.sonar, config.robot.radius_m, corners, env.spec.walls,
        env.num_robots, config.sim.dt_s,
    )  # fmt: skip
    mounts, angles = ray_pattern(config.sonar)
    team = make_team(policy)
    team.reset({agent: seed for agent in env.agents})
    n = env.num_robots
    last_seen = np.full((n, n), -(10**9))
    errs = ERRS
    step = 0
    while env.agents:
        batch = env.observation_batch()
        rows = np.array([int(a.split("_")[1]) for a in batch.agents])
        ranges, poses = np.zeros((n, 16)), np.zeros((n, 3))
        active = np.zeros(n, dtype=bool)
        ranges[rows] = batch.sonar_ranges_m
        poses[rows, :2], poses[rows, 2] = batch.positions_world, batch.headings_rad
        active[rows] = True
        table, counts = tracker.update(ranges, poses, np.zeros((n, 2)), active)
        truth = env.core.world.poses.copy()
        first, alone = _ray_hits(truth, mounts, angles, walls, corners)
        per = len(angles) // NUM_TRANSDUCERS
        heard = first_returns(truth, np.column_stack((mounts, angles)), per, walls, corners)
        for i in rows:
            others = [j for j in rows if j != i]
            est = truth[i, :2] + table[i, : counts[i], :2]
            pairs, ghosts = _greedy(est, truth[others, :2], 0.5)
            for g in ghosts:
                gaps = np.hypot(*(truth[others, :2] - est[g]).T)
                ghost_gap.append(float(np.min(gaps)))
                kind = "duplicate" if int(np.argmin(gaps)) in pairs else "misplaced"
                if gaps.min() > 1.0:
                    kind = "far"
                state = _state_of(tracker, i, table[i, g, :2] + poses[i, :2])
                reach = float(np.hypot(*table[i, g, :2]))
                where = "<1.5 m" if reach < 1.5 else ("1.5-2.5 m" if reach < 2.5 else ">2.5 m")
                classes[f"ghost {kind} {state} at {where}"] += 1
            for jj, j in enumerate(others):
                gap = truth[j, :2] - truth[i, :2]
                dist = float(np.hypot(*gap))
                visible = bool(heard[i, j])  # a transducer's nearest return is on it
                if visible:
                    last_seen[i, j] = step
                (ax, ay), (bx, by) = truth[i, :2], truth[j, :2]
                if dist > 2.5 or segment_blocked(ax, ay, bx, by, walls):
                    continue
                kind = "visible" if visible else ("occluded" if alone[i, :, j].any() else "gap")
                found = jj in pairs
                if per == 1 and visible and int((first[i] == j).sum()) == 1:
                    # where across its footprint the only beam on it struck: the true centre's
                    # distance from that beam's axis, the floor of a one-beam estimate
                    r = int(np.flatnonzero(first[i] == j)[0])
                    heading = truth[i, 2] + angles[r]
                    c, s_ = np.cos(truth[i, 2]), np.sin(truth[i, 2])
                    ox = truth[i, 0] + c * mounts[r, 0] - s_ * mounts[r, 1]
                    oy = truth[i, 1] + s_ * mounts[r, 0] + c * mounts[r, 1]
                    off = -(truth[j, 0] - ox) * np.sin(heading) + (truth[j, 1] - oy) * np.cos(
                        heading
                    )
                    ERRS.setdefault("one-beam |true centre - beam axis|", []).append(abs(off))
                classes[f"{kind} {'found' if found else 'missed'}"] += 1
                if found:
                    err = est[pairs[jj]] - truth[j, :2]
                    u = gap / max(dist, 1e-9)
                    state = _state_of(tracker, i, est[pairs[jj]])
                    beams = int((first[i] == j).sum())  # rays, for the cone
                    key = f"{state}, {min(beams, 2)} beams"
                    errs.setdefault(key, []).append(float(np.hypot(*err)))
                    depth.append(float(err @ u))
                    across.append(float(u[0] * err[1] - u[1] * err[0]))
                else:
                    ago = step - last_seen[i, j]
                    age = "<=1 s" if ago <= 10 else ("1-5 s" if ago <= 50 else ">5 s or never")
                    classes[f"{kind} missed, last seen {age} ago"] += 1
                if not found and step - last_seen[i, j] <= 10:
                    classes[
                        f"missed, seen <=1 s ago ({kind}): " + _why(tracker, i, truth[j], poses[i])
                    ] += 1
        env.step_array(team.act_batch(batch))
        step += 1


def _state_of(tracker: SonarTracker, i: int, xy: np.ndarray) -> str:
    """Status of the track at ``xy`` (an output row)."""
    gaps = np.hypot(tracker._x[i, :, 0] - xy[0], tracker._x[i, :, 1] - xy[1])
    gaps[tracker._status[i] == kernels.FREE] = np.inf
    t = int(np.argmin(gaps))
    if tracker._status[i, t] == kernels.TENTATIVE:
        return "tentative"
    since = int(tracker._since[i, t])
    if since == 0:
        return "confirmed, paired"
    return "confirmed, unseen " + ("1-5" if since <= 5 else ("6-20" if since <= 20 else ">20"))


def _why(tracker: SonarTracker, i: int, true_xy: np.ndarray, pose: np.ndarray) -> str:
    """What the tracker holds near a missed neighbour."""
    status, x = tracker._status[i], tracker._x[i]
    live = status != kernels.FREE
    if not live.any():
        return "no track at all"
    gaps = np.hypot(x[:, 0] - true_xy[0], x[:, 1] - true_xy[1])
    gaps[~live] = np.inf
    t = int(np.argmin(gaps))
    state = "confirmed" if status[t] == kernels.CONFIRMED else "tentative"
    if status[t] == kernels.TENTATIVE and np.hypot(*(x[t, :2] - pose[:2])) >= 1.5:
        state = "tentative (beyond near_m)"
    if gaps[t] <= 0.5:
        return f"{state} track within 0.5 m (not reported or taken by another)"
    if gaps[t] <= 1.0:
        return f"{state} track 0.5-1.0 m off"
    return "no track within 1 m"


ERRS: dict[str, list[float]] = {}


def _report(
    scenario: str, classes: Counter[str], depth: np.ndarray, across: np.ndarray, gg: np.ndarray
) -> None:
    total = sum(v for k, v in classes.items() if k.endswith((" found", " missed")))
    print(f"== {scenario}: {total} neighbour-steps within 2.5 m in line of sight")
    for kind in ("visible", "occluded", "gap"):
        f, m = classes[f"{kind} found"], classes[f"{kind} missed"]
        if f + m:
            print(f"  {kind:<9} {f + m:6d} ({(f + m) / total:5.1%})  recall {f / (f + m):.3f}")
    for key in sorted(k for k in classes if "last seen" in k):
        print(f"  {key}: {classes[key]}")
    for key in sorted(k for k in classes if k.startswith(("missed,", "ghost"))):
        print(f"  {key}: {classes[key]}")
    if len(depth):
        print(
            f"  matched error: depth median {np.median(depth):+.3f} m "
            f"(|.| {np.median(abs(depth)):.3f}), across |.| median "
            f"{np.median(abs(across)):.3f}, norm median "
            f"{np.median(np.hypot(depth, across)):.3f}"
        )
    for key in sorted(ERRS):
        v = np.array(ERRS[key])
        print(f"  err {key:<28} n {len(v):6d} median {np.median(v):.3f}")
    ERRS.clear()
    if len(gg):
        print(
            f"  ghosts {len(gg)}: nearest robot <0.8 m {np.mean(gg < 0.8):.2f}, "
            f"0.8-1.5 m {np.mean((gg >= 0.8) & (gg < 1.5)):.2f}, >=1.5 m {np.mean(gg >= 1.5):.2f}"
        )


if __name__ == "__main__":
    main()
