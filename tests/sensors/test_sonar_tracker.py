import math
import re

import numpy as np
import pytest

import corca_env
from corca_env.config import (
    ConfigError,
    EnvConfig,
    PerceptionConfig,
    RobotConfig,
    SonarConfig,
    TrackerConfig,
    from_dict,
)
from corca_env.physics.robot import footprint_corners
from corca_env.policies.team import make_team
from corca_env.sensors.estimation_quality import EstimationQuality
from corca_env.sensors.grid import near_pairs
from corca_env.sensors.sonar import SonarRing
from corca_env.sensors.sonar_tracker import SonarTracker
from corca_env.sensors.sonar_tracker_kernels import _distinct_from_rest

ALL = np.ones(8, dtype=bool)

ROBOT = RobotConfig()
CORNERS = footprint_corners(ROBOT)
DT = 0.1
# a 10 m x 8 m room with a pillar, corners at (+-5, +-4)
ROOM = np.array(
    [
        [[-5.0, -4.0], [5.0, -4.0]], [[5.0, -4.0], [5.0, 4.0]], [[5.0, 4.0], [-5.0, 4.0]],
        [[-5.0, 4.0], [-5.0, -4.0]], [[2.0, 2.0], [2.5, 2.0]], [[2.5, 2.0], [2.5, 2.5]],
    ]
)  # fmt: skip


def _scan(poses: np.ndarray, sonar: SonarConfig, rng: np.random.Generator) -> np.ndarray:
    ring = SonarRing(sonar)
    visible = np.ones(len(poses), dtype=bool)
    offsets, candidates, _ = near_pairs(poses[:, :2], visible, ring.reach_m + ROBOT.radius_m)
    return ring.scan(poses, offsets, candidates, ROOM.reshape(-1, 4), CORNERS, ROBOT.radius_m, rng)


def _tracker(n: int, sonar: SonarConfig, **params: float) -> SonarTracker:
    return SonarTracker(TrackerConfig(**params), sonar, ROBOT.radius_m, CORNERS, ROOM, n, DT)


def _feed(tracker: SonarTracker, poses: np.ndarray, ranges: np.ndarray):
    n = len(poses)
    return tracker.update(ranges, poses, np.zeros((n, 2)), np.ones(n, dtype=bool))


@pytest.mark.parametrize(
    "sonar",
    [SonarConfig(), SonarConfig(model="cone"), SonarConfig(model="cone", noise_std_m=0.02)],
    ids=["single_ray", "cone", "cone_noisy"],
)
def test_walls_alone_never_make_a_track(sonar: SonarConfig) -> None:
    tracker = _tracker(1, sonar)
    rng = np.random.default_rng(0)
    pose = np.array([[0.0, 0.0, 0.0]])
    for step in range(300):  # drive and turn about the room, near walls and the pillar
        pose = np.array([[4.0 * math.sin(0.01 * step), 3.0 * math.sin(0.023 * step), 0.05 * step]])
        _, counts = _feed(tracker, pose, _scan(pose, sonar, rng))
        assert counts[0] == 0, step
    assert not tracker._status.any()


def test_a_robot_in_front_of_a_wall_is_tracked() -> None:
    sonar = SonarConfig()
    tracker = _tracker(2, sonar)
    poses = np.array([[0.0, 0.0, 0.0], [1.5, 0.1, 0.4]])
    for _ in range(10):
        table, counts = _feed(tracker, poses, _scan(poses, sonar, np.random.default_rng(0)))
    assert counts[0] == 1 and counts[1] == 1
    assert np.hypot(*(table[0, 0, :2] - [1.5, 0.1])) < 0.2
    assert np.hypot(*(table[1, 0, :2] - [-1.5, -0.1])) < 0.2
    assert table[0, 0, 4] >= ROBOT.radius_m


def test_a_robot_approaching_at_half_a_metre_per_second_gets_its_velocity() -> None:
    sonar = SonarConfig()
    tracker = _tracker(2, sonar)
    errors, seen = [], None
    for step in range(45):  # robot 1 drives at robot 0 from 3.5 m away, slightly off axis
        poses = np.array([[-2.0, 0.0, 0.0], [1.5 - 0.05 * step, 0.2, math.pi]])
        ranges = _scan(poses, sonar, np.random.default_rng(0))
        table, counts = _feed(tracker, poses, ranges)
        if seen is None and ranges[0, 3] < 3.0:
            seen = step  # it enters the beams (the 20 degree gap ahead hid it until now)
        if seen is not None and step >= seen + 10:  # one second after it came into view
            assert counts[0] == 1, step
            errors.append(np.hypot(*(table[0, 0, 2:4] - [-0.5, 0.0])))
    assert len(errors) > 10 and max(errors) < 0.1, np.round(errors, 3)


def _crossing_velocity_errors(ahead_m: float, **params: float) -> np.ndarray:
    """Velocity errors of a robot crossing ``ahead_m`` in front of robot 0 at 0.5 m/s.

    It drives nose first from 2.5 m to the left to 2.5 m to the right. The errors are those
    from 1 s after a front transducer (headings +-30 and +-10 degrees) first hears it, while
    its centre's bearing is within +-30 degrees (where the front beams, 20 degrees apart, lie
    across its path); inf where it is not reported.
    """
    sonar = SonarConfig()
    tracker = _tracker(2, sonar, **params)
    errors, heard = [], None
    for step in range(100):
        y = 2.5 - 0.05 * step
        poses = np.array([[0.0, 0.0, 0.0], [ahead_m, y, -math.pi / 2]])
        ranges = _scan(poses, sonar, np.random.default_rng(0))
        table, counts = _feed(tracker, poses, ranges)
        if heard is None and (ranges[0, 2:6] < ahead_m + 0.5).any():
            heard = step
        if heard is not None and step >= heard + 10 and abs(math.atan2(y, ahead_m)) <= math.pi / 6:
            errors.append(np.hypot(*(table[0, 0, 2:4] - [0.0, -0.5])) if counts[0] else np.inf)
    return np.array(errors)


@pytest.mark.parametrize("ahead_m", [1.0, 1.5])
def test_one_robot_crossing_at_half_a_metre_per_second_has_its_velocity_after_one_second(
    ahead_m: float,
) -> None:
    errors = _crossing_velocity_errors(ahead_m)
    assert len(errors) >= 20 and errors.max() < 0.1, np.round(errors, 3)


def test_without_beam_to_beam_transits_a_crossing_robot_reads_far_slower() -> None:
    # sliding along a beam, a robot's range stays the same: the point measurement alone sees
    # it nearly standing until it has moved from beam to beam
    errors = _crossing_velocity_errors(1.5, edge_std_m=0.0)
    assert errors.max() > 0.3, np.round(errors, 3)


def test_a_ghost_dies_within_two_steps_of_a_contradicting_beam() -> None:
    sonar = SonarConfig()
    tracker = _tracker(1, sonar)
    pose = np.array([[0.0, 0.0, 0.0]])
    true = _scan(pose, sonar, np.random.default_rng(0))
    fake = true.copy()
    fake[0, 3] = 1.5  # a front beam reports an echo that is not there
    for _ in range(6):
        _, counts = _feed(tracker, pose, fake)
    assert counts[0] == 1  # the ghost was confirmed
    steps = 0
    while counts[0] and steps < 5:  # the beams now read the wall behind it: far longer
        _, counts = _feed(tracker, pose, true)
        steps += 1
    assert counts[0] == 0 and steps <= 2, steps
    assert not tracker._status.any()


def _run(tracker: SonarTracker, steps: int, perturb_robot: int | None = None):
    sonar = tracker.sonar
    rng = np.random.default_rng(3)
    out = []
    for step in range(steps):
        poses = np.array(
            [
                [-2.0 + 0.04 * step, 0.0, 0.0],
                [1.0, -2.0 + 0.04 * step, math.pi / 2],
                [2.0 - 0.03 * step, 1.5, math.pi],
            ]
        )
        ranges = _scan(poses, sonar, rng)
        if perturb_robot is not None:
            ranges[perturb_robot] = np.roll(ranges[perturb_robot], step) * 0.9
            poses[perturb_robot, 2] += 0.3
        out.append(_feed(tracker, poses, ranges))
    return out


@pytest.mark.parametrize("model", ["single_ray", "cone"])
def test_same_inputs_give_identical_outputs(model: str) -> None:
    sonar = SonarConfig(model=model, noise_std_m=0.02, dropout_prob=0.05)
    first = _run(_tracker(3, sonar), 60)
    second_tracker = _tracker(3, sonar)
    second = _run(second_tracker, 60)
    assert any(counts.any() for _, counts in first)
    for (t1, c1), (t2, c2) in zip(first, second, strict=True):
        assert np.array_equal(t1, t2) and np.array_equal(c1, c2)
    second_tracker.reset()
    for (t1, c1), (t2, c2) in zip(first, _run(second_tracker, 60), strict=True):
        assert np.array_equal(t1, t2) and np.array_equal(c1, c2)


def test_a_robots_estimate_ignores_the_other_robots_inputs() -> None:
    sonar = SonarConfig()
    plain = _run(_tracker(3, sonar), 60)
    changed = _run(_tracker(3, sonar), 60, perturb_robot=2)
    assert any(not np.array_equal(a[1][2], b[1][2]) or not np.array_equal(a[0][2], b[0][2])
               for a, b in zip(plain, changed, strict=True))  # fmt: skip
    for (t1, c1), (t2, c2) in zip(plain, changed, strict=True):
        assert np.array_equal(c1[:2], c2[:2])
        k = max(c1[:2].max(), 0)
        assert np.array_equal(t1[:2, :k], t2[:2, :k])


def test_inactive_robots_report_nothing() -> None:
    tracker = _tracker(2, SonarConfig())
    poses = np.array([[0.0, 0.0, 0.0], [1.5, 0.0, 0.0]])
    ranges = _scan(poses, SonarConfig(), np.random.default_rng(0))
    for _ in range(5):
        _, counts = tracker.update(ranges, poses, np.zeros((2, 2)), np.array([True, False]))
    assert counts[1] == 0 and counts[0] == 1


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("gate_chi2", -1.0),
        ("confirm_hits", 0),
        ("wall_margin_m", -0.1),
        ("max_tracks", 100),
        ("transit_sigma_across_m", 0.0),
        ("near_ahead_m", -1.0),
        ("ahead_half_angle_deg", 120.0),
    ],
)
def test_bad_parameters_name_the_field(field: str, value: float) -> None:
    with pytest.raises(ConfigError, match=re.escape(f"perception.tracker.{field}=")):
        TrackerConfig(**{field: value})
    with pytest.raises(ConfigError, match=re.escape(f"perception.tracker.{field}=")):
        from_dict(EnvConfig, {"perception": {"tracker": {field: value}}})


def test_confirm_hits_cannot_exceed_the_window() -> None:
    with pytest.raises(ConfigError, match=r"perception\.tracker\.confirm_hits="):
        TrackerConfig(confirm_hits=6, confirm_window=5)


def test_perception_model_is_exact_or_sonar() -> None:
    assert PerceptionConfig().model == "exact"
    assert PerceptionConfig(model="sonar").model == "sonar"
    with pytest.raises(ConfigError, match=r"perception\.model='sonr'.*did you mean 'sonar'"):
        from_dict(EnvConfig, {"perception": {"model": "sonr"}})


def test_estimation_quality_counts_recall_errors_and_ghosts() -> None:
    positions = np.array([[0.0, 0.0], [1.0, 0.0], [4.0, 0.0]])
    velocities = np.array([[0.0, 0.0], [0.5, 0.0], [0.0, 0.0]])
    active = np.ones(3, dtype=bool)
    table = np.zeros((3, 2, 5))
    table[0, 0] = [1.1, 0.0, 0.4, 0.0, 0.5]  # robot 1, 0.1 m and 0.1 m/s off
    table[0, 1] = [0.0, 2.0, 0.0, 0.0, 0.5]  # nobody there: a ghost
    counts = np.array([2, 0, 0])
    quality = EstimationQuality()
    quality.update(positions, velocities, active, table, counts)
    summary = quality.summary()
    assert summary["recall_2p5m"] == pytest.approx(1 / 2)  # robot 0 found 1, robot 1 found 0
    assert summary["position_error_median_m"] == pytest.approx(0.1)
    assert summary["velocity_error_median_mps"] == pytest.approx(0.1)
    assert summary["ghosts_per_robot_step"] == pytest.approx(1 / 3)


def _own_inputs_episode(steps: int) -> tuple[object, list[dict], list[tuple]]:
    """A sonar-perception crossing run with C-ORCA: the env, each step's own inputs and tables."""
    env = corca_env.parallel_env("crossing", perception={"model": "sonar"}, max_cycles=steps)
    env.reset(seed=3)
    team = make_team("corca")
    team.reset({a: 0 for a in env.agents})
    inputs, tables = [], []
    while env.agents:
        batch = env.observation_batch()
        poses = np.column_stack((batch.positions_world, batch.headings_rad))
        inputs.append({"sonar": batch.sonar_ranges_m, "poses": poses})
        tables.append((batch.neighbors, batch.neighbor_counts))
        env.step_array(team.act_batch(batch))
    return env, inputs, tables


def test_no_oracle_leak_own_inputs_reproduce_the_env_neighbour_lists() -> None:
    env, inputs, tables = _own_inputs_episode(80)
    config = env.config
    tracker = SonarTracker(
        config.perception.tracker, config.sonar, config.robot.radius_m,
        footprint_corners(config.robot), env.spec.walls, 8, config.sim.dt_s,
    )  # fmt: skip
    for step, (own, (table, counts)) in enumerate(zip(inputs, tables, strict=True)):
        got, got_counts = tracker.update(own["sonar"], own["poses"], np.zeros((8, 2)), ALL)
        np.testing.assert_array_equal(got_counts, counts, err_msg=f"step {step}")
        width = max(int(counts.max()), 1)
        np.testing.assert_array_equal(got[:, :width], table[:, :width], err_msg=f"step {step}")
    assert sum(int(c.sum()) for _, c in tables) > 0  # robots were tracked at all


def test_sonar_perception_is_deterministic_and_scored_in_the_summary() -> None:
    summaries = []
    for _ in range(2):
        env = corca_env.parallel_env("crossing", perception={"model": "sonar"}, max_cycles=60)
        env.reset(seed=5)
        while env.agents:
            env.step_array(np.tile([0.5, 0.0], (len(env.agents), 1)))
        summaries.append(env.episode_summary())
    assert summaries[0] == summaries[1]
    assert 0.0 <= summaries[0]["estimator_recall_2p5m"] <= 1.0
    assert summaries[0]["estimator_ghosts_per_robot_step"] >= 0.0


@pytest.mark.parametrize(("distance", "reported"), [(1.2, True), (2.5, False)])
def test_a_near_robot_is_reported_on_its_first_echo_with_a_wider_radius(
    distance: float, reported: bool
) -> None:
    sonar = SonarConfig()
    poses = np.array([[0.0, 0.0, 0.0], [distance, 0.1, 0.0]])
    ranges = _scan(poses, sonar, np.random.default_rng(0))
    table, counts = _feed(_tracker(2, sonar), poses, ranges)
    assert counts[0] == int(reported)  # tentative: reported only within near_m
    if reported:
        assert table[0, 0, 4] >= ROBOT.radius_m + TrackerConfig().tentative_inflation_m
    _, counts = _feed(_tracker(2, sonar, near_m=0.0, near_ahead_m=0.0), poses, ranges)
    assert counts[0] == 0  # without near_m and near_ahead_m, only confirmed tracks


@pytest.mark.parametrize(
    ("bearing_deg", "near_ahead_m", "reported"),
    [(3.0, 2.0, True), (60.0, 2.0, False), (3.0, 1.5, False)],
    ids=["ahead", "to-the-side", "sector-off"],
)
def test_a_robot_first_echoed_ahead_is_reported_farther_out_than_one_to_the_side(
    bearing_deg: float, near_ahead_m: float, reported: bool
) -> None:
    """1.8 m away: beyond ``near_m`` (1.5 m), inside the sector ahead's ``near_ahead_m``."""
    sonar = SonarConfig()
    angle = math.radians(bearing_deg)
    poses = np.array([[0.0, 0.0, 0.0], [1.8 * math.cos(angle), 1.8 * math.sin(angle), 0.0]])
    ranges = _scan(poses, sonar, np.random.default_rng(0))
    _, counts = _feed(_tracker(2, sonar, near_ahead_m=near_ahead_m), poses, ranges)
    assert counts[0] == int(reported)  # one echo: a tentative track, not yet confirmed


@pytest.mark.parametrize(
    ("deadband", "standing"), [(TrackerConfig().velocity_deadband_std, True), (0.0, False)]
)
def test_a_standing_robot_is_reported_standing_despite_range_noise(
    deadband: float, standing: bool
) -> None:
    sonar = SonarConfig(noise_std_m=0.02)
    tracker = _tracker(2, sonar, velocity_deadband_std=deadband)
    rng = np.random.default_rng(0)
    poses = np.array([[0.0, 0.0, 0.0], [1.8, 0.2, 0.3]])
    speeds = []
    for step in range(60):
        table, counts = _feed(tracker, poses, _scan(poses, sonar, rng))
        if step >= 20:
            assert counts[0] == 1
            speeds.append(np.hypot(*table[0, 0, 2:4]))
    assert (max(speeds) == 0.0) == standing, max(speeds)


def test_a_velocity_is_told_from_rest_by_its_spread_along_itself() -> None:
    spread = np.zeros((4, 4))
    spread[2, 2], spread[3, 3] = 0.2**2, 0.5**2  # velocity known to 0.2 m/s in x, 0.5 in y
    assert _distinct_from_rest(spread, -0.3, 0.0, 0.75)  # along the well-known axis: moving
    assert not _distinct_from_rest(spread, 0.0, 0.3, 0.75)  # as fast across: within the noise
    assert not _distinct_from_rest(spread, -0.3, 0.0, 2.0)


def test_an_oncoming_robot_is_reported_coming_from_its_second_estimate() -> None:
    sonar = SonarConfig()
    tracker = _tracker(2, sonar)
    rng = np.random.default_rng(0)
    speed = 0.6
    velocities = np.array([[speed, 0.0], [-speed, 0.0]])
    estimates = []
    for step in range(30):  # two robots driving at each other, 0.1 m off one line
        travelled = speed * DT * step
        poses = np.array([[travelled, 0.0, 0.0], [4.0 - travelled, 0.1, math.pi]])
        table, counts = tracker.update(_scan(poses, sonar, rng), poses, velocities, ALL[:2])
        if counts[0]:
            estimates.append(table[0, 0].copy())
    assert len(estimates) >= 5
    assert estimates[0][2] == 0.0  # the first echo: no velocity yet
    assert all(e[2] < -0.3 for e in estimates[1:5]), [e[2] for e in estimates[:5]]


def _first_echo_bearing_errors(tolerance: float) -> list[float]:
    sonar = SonarConfig(model="cone")
    errors = []
    for bearing in np.radians(np.arange(-45.0, 46.0, 5.0)):  # the front cones, 2.5 m away
        poses = np.array([[0.0, 0.0, 0.0], [2.5 * np.cos(bearing), 2.5 * np.sin(bearing), 0.0]])
        tracker = _tracker(2, sonar, cone_overlap_tol_m=tolerance, near_m=3.0)
        table, counts = _feed(tracker, poses, _scan(poses, sonar, np.random.default_rng(0)))
        if counts[0]:
            seen = math.atan2(table[0, 0, 1], table[0, 0, 0])
            errors.append(abs(math.degrees(seen - bearing)))
    return errors


def test_overlapping_cones_narrow_the_bearing_of_an_echo() -> None:
    refined, axis = _first_echo_bearing_errors(0.15), _first_echo_bearing_errors(0.0)
    assert len(refined) == len(axis) >= 17
    assert np.mean(refined) < 0.75 * np.mean(axis), (np.mean(refined), np.mean(axis))


@pytest.mark.parametrize(("near_coast", "kept"), [(50, True), (0, False)])
def test_a_near_track_coasts_longer_through_lost_readings(near_coast: int, kept: bool) -> None:
    sonar = SonarConfig(dropout_prob=0.05)  # max-range readings then prove nothing
    tracker = _tracker(2, sonar, near_coast_max_steps=near_coast)
    poses = np.array([[0.0, 0.0, 0.0], [1.2, 0.1, 0.0]])
    ranges = _scan(poses, SonarConfig(), np.random.default_rng(0))
    for _ in range(6):
        _, counts = _feed(tracker, poses, ranges)
    assert counts[0] == 1
    lost = ranges.copy()
    lost[0] = sonar.range_max_m  # robot 0 hears nothing for 3 s
    for _ in range(30):
        _, counts = _feed(tracker, poses, lost)
    assert counts[0] == int(kept)


@pytest.mark.parametrize(("push_m", "kept"), [(1.5, True), (0.0, False)])
def test_an_unseen_near_track_is_pushed_into_the_gaps_or_deleted(push_m: float, kept: bool) -> None:
    sonar = SonarConfig()
    tracker = _tracker(1, sonar, gap_push_m=push_m)
    pose = np.array([[0.0, 0.0, 0.0]])
    true = _scan(pose, sonar, np.random.default_rng(0))
    fake = true.copy()
    fake[0, 3] = 1.0  # a robot 1 m ahead on one front beam
    for _ in range(6):
        _, counts = _feed(tracker, pose, fake)
    assert counts[0] == 1
    for _ in range(4):  # that beam reads the wall again
        table, counts = _feed(tracker, pose, true)
    assert counts[0] == int(kept)
    if kept:  # no longer on the free beam: pushed off its axis
        assert abs(table[0, 0, 1] - 0.0) > 0.1 or np.hypot(*table[0, 0, :2]) < 0.9
