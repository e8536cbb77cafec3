"""C-ORCA's rules on hand-built situations: who yields, which side, who changes lane, switches."""

import dataclasses
import math
from collections.abc import Callable

import numpy as np
import pytest

from corca_env.config import ConfigError, configs_dir
from corca_env.data_types import RobotObservation
from corca_env.policies.base import Policy
from corca_env.policies.corca import CorcaParams, CorcaPolicy, RuleSwitches, RuleThresholds
from corca_env.policies.corca import rules as r
from corca_env.policies.corca.kernel import responsibilities
from corca_env.policies.corca.rules.base import Neighborhood, RuleConstants
from corca_env.policies.corca.rules.keep_left import lane_velocity
from corca_env.policies.corca.rules.overtaking import overtakers
from corca_env.policies.corca.rules.recovery import compass_yields
from corca_env.policies.registry import make_policy

Obs = Callable[..., RobotObservation]
TH = RuleThresholds()
C = r.constants(TH)


def pair(make: Obs, me: tuple, other: tuple, **extra: object) -> RobotObservation:
    """Observation of ``me = (position, velocity, goal)`` seeing ``other = (position, vel)``."""
    pos, vel, goal = (np.asarray(v, dtype=float) for v in me)
    o_pos, o_vel = (np.asarray(v, dtype=float) for v in other)
    row = np.array([[*(o_pos - pos), *o_vel, 0.402]])
    return make(position_world=pos, velocity_world=vel, goal_world=goal, neighbors=row, **extra)


def shares_of(obs: RobotObservation, params: CorcaParams | None = None) -> np.ndarray:
    p = params or CorcaParams()
    rows = obs.neighbors
    direction = r.unit(obs.goal_world - obs.position_world)
    combined = obs.radius_m + p.orca.safety_margin_m + rows[:, 4]
    c = r.constants(p.thresholds)
    rel = r.relations(rows[:, :2], rows[:, 2:4], obs.velocity_world, direction, combined, 2.0, c)
    return responsibilities(rel, np.zeros(len(rows), dtype=bool), r.flags(p.rules), c)


def view(rel_pos: np.ndarray, **fields: object) -> Neighborhood:
    """A :class:`Neighborhood` of the neighbours at ``rel_pos``, zeros where not given."""
    k = len(rel_pos)
    base: dict[str, object] = {
        "position": np.zeros(2), "velocity": np.zeros(2), "direction": np.array([1.0, 0.0]),
        "radius": 0.5, "body_radius": 0.5, "squeeze_radius": 0.5, "squeeze_cut": 0.0,
        "rel_pos": np.asarray(rel_pos, dtype=float),
        "neighbor_vel": np.zeros((k, 2)), "combined": np.ones(k),
        "rel": np.zeros((k, 6), dtype=bool),
    }  # fmt: skip
    return Neighborhood(**{**base, **fields})  # type: ignore[arg-type]


def test_conflict_test_is_point_symmetric() -> None:
    rng = np.random.default_rng(3)
    rel_pos = rng.uniform(-3, 3, (500, 2))
    rel_vel = rng.uniform(-1.4, 1.4, (500, 2))
    radius = np.full(500, 0.9)
    a = r.in_velocity_obstacle(rel_pos, rel_vel, radius, 2.0)
    np.testing.assert_array_equal(a, r.in_velocity_obstacle(-rel_pos, -rel_vel, radius, 2.0))
    assert a.any() and not a.all()


def test_crossing_the_robot_with_the_other_on_its_right_yields(make_observation: Obs) -> None:
    a = ((0, 0), (0.7, 0), (5, 0))
    b = ((1.5, -1.5), (0, 0.7), (1.5, 3.5))
    obs_a = pair(make_observation, a, b[:2])
    obs_b = pair(make_observation, b, a[:2])
    assert shares_of(obs_a).tolist() == [TH.yield_share]  # B comes from A's right: A yields
    assert shares_of(obs_b).tolist() == [0.5]  # A is on B's left: B keeps ORCA's half
    pref = np.array([0.7, 0.0])
    alone = CorcaPolicy(CorcaParams.from_dict({"rules": {"left_turn": False}}))
    plain = CorcaPolicy(
        CorcaParams.from_dict({"rules": {"left_turn": False, "right_priority": False}})
    )
    deviation_on = np.linalg.norm(alone.desired_velocity(obs_a) - pref)
    deviation_off = np.linalg.norm(plain.desired_velocity(obs_a) - pref)
    assert deviation_on > deviation_off + 0.05


def test_right_priority_switch_leaves_orca_shares(make_observation: Obs) -> None:
    obs = pair(make_observation, ((0, 0), (0.7, 0), (5, 0)), ((1.5, -1.5), (0, 0.7)))
    off = CorcaParams.from_dict({"rules": {"right_priority": False}})
    assert shares_of(obs, off).tolist() == [0.5]


@pytest.mark.parametrize("drive", ["omni", "diff"])
def test_head_on_robots_each_turn_to_their_own_left(make_observation: Obs, drive: str) -> None:
    a = ((0, 0), (0.5, 0), (5, 0))
    b = ((2.5, 0), (-0.5, 0), (-2.5, 0))
    heading_b = {"heading_rad": np.pi}
    va = CorcaPolicy().desired_velocity(pair(make_observation, a, b[:2], drive=drive))
    vb = CorcaPolicy().desired_velocity(pair(make_observation, b, a[:2], drive=drive, **heading_b))
    assert va[1] > 0.05 and vb[1] < -0.05  # A passes north, B south: right side to right side
    np.testing.assert_allclose(va, -vb, atol=1e-9)  # mirrored conclusions
    off = CorcaParams.from_dict({"rules": {"left_turn": False}})
    va_off = CorcaPolicy(off).desired_velocity(pair(make_observation, a, b[:2], drive=drive))
    assert abs(va_off[1]) < 1e-9  # without the rule ORCA's symmetry stays


def test_overtaker_changes_lane_to_the_right_and_overtaken_keeps_left(
    make_observation: Obs,
) -> None:
    fast = ((0, 0), (0.7, 0), (8, 0))
    slow = ((1.2, 0), (0.3, 0), (6, 0))
    v_fast = CorcaPolicy().desired_velocity(pair(make_observation, fast, slow[:2]))
    assert v_fast[1] < -0.05
    coming = pair(make_observation, slow, ((-1.3, 0), (0.7, 0)), max_speed_mps=0.3)
    assert CorcaPolicy().desired_velocity(coming)[1] > 0.0  # keeps left
    slow_obs = pair(make_observation, slow, fast[:2], max_speed_mps=0.3)
    passing = ((-0.8, -0.9), (0.7, 0))  # beside, not in conflict
    beside = pair(make_observation, slow, passing, max_speed_mps=0.3)
    assert np.hypot(*CorcaPolicy().desired_velocity(beside)) <= 0.3 + 1e-9  # does not speed up
    rows = slow_obs.neighbors
    direction = np.array([1.0, 0.0])
    rel = r.relations(
        rows[:, :2], rows[:, 2:4], slow_obs.velocity_world, direction, np.array([0.854]), 2.0, C
    )
    nb = view(
        rows[:, :2], direction=direction, rel=rel, neighbor_vel=rows[:, 2:4],
        velocity=slow_obs.velocity_world,
    )  # fmt: skip
    behind = overtakers(nb, 0.3, C)
    shares = responsibilities(rel, behind, r.flags(CorcaParams().rules), C)
    assert behind.tolist() == [True] and shares.tolist() == [TH.yield_share]
    off = CorcaParams.from_dict({"rules": {"overtaking": False}})
    v_off = CorcaPolicy(off).desired_velocity(pair(make_observation, fast, slow[:2]))
    assert abs(v_off[1]) < 1e-9  # follows in its lane


def test_keep_left_lane_hugs_the_left_wall_of_a_corridor(make_observation: Obs) -> None:
    walls = np.array([[[-20.0, -1.0], [20.0, -1.0]], [[-20.0, 1.0], [20.0, 1.0]]])  # 2 m wide
    me = ((0, -0.4), (0.5, 0), (8, -0.4))
    oncoming = ((2.5, 0.4), (-0.5, 0.0))
    on = CorcaParams.from_dict({"rules": {"keep_left": True, "left_turn": False}})
    off = CorcaParams.from_dict({"rules": {"keep_left": False, "left_turn": False}})
    obs = pair(make_observation, me, oncoming, walls=walls)
    lane_y, plain_y = (
        CorcaPolicy(on).desired_velocity(obs)[1],
        CorcaPolicy(off).desired_velocity(obs)[1],
    )
    assert lane_y > 0.05 and plain_y < 0.0  # to the left lane; off: ORCA avoids to the right
    far = pair(make_observation, me, ((6.0, 0.4), (-0.5, 0.0)), walls=walls)
    assert CorcaPolicy(on).desired_velocity(far)[1] > 0.05  # a lane whether or not one comes
    near_only = CorcaParams.from_dict(
        {"rules": {"keep_left": True, "left_turn": False}, "thresholds": {"lane_range_m": 3.0}}
    )
    assert CorcaPolicy(near_only).desired_velocity(obs)[1] > 0.05
    assert abs(CorcaPolicy(near_only).desired_velocity(far)[1]) < 1e-9  # nobody coming near
    open_space = pair(make_observation, me, oncoming)
    no_walls = CorcaPolicy(on).desired_velocity(open_space)[1]
    assert no_walls == CorcaPolicy(off).desired_velocity(open_space)[1]  # open space: no lane
    lane = lane_velocity(np.zeros(2), np.zeros(2), np.array([6.0, 0]), 0.3, 1.5, 0.7)
    np.testing.assert_allclose(np.hypot(*lane), 0.7)  # the overtaken robot's lane
    assert lane[1] > 0


def test_lane_centre_is_a_quarter_width_from_the_left_wall_but_at_least_the_own_radius() -> None:
    from corca_env.policies.corca.rules.keep_left import free_across, lane_shift

    def shift(y: float, half_width: float, need: float = 0.0, radius: float = 0.558) -> float:
        nb = view(np.zeros((0, 2)), position=np.array([0.0, y]), radius=radius)
        return lane_shift(nb, free_across(nb, corridor(half_width), C), C, need)

    assert shift(-0.4, 1.5) == pytest.approx(1.9 - 0.75)  # 3 m: a quarter width, 0.75 m
    assert shift(-0.4, 1.0) == pytest.approx(1.4 - 0.558)  # 2 m: the radius, hugging the wall
    assert shift(0.0, 0.6) == pytest.approx(0.6 - 0.558)  # a doorway 1.2 m wide: near its middle
    assert shift(0.0, 2.5) == 0.0  # 5 m: open space, no lane
    # two lanes of diff-drive P3-ATs (ORCA radius 0.558, the other seen 0.438 + 0.05) need
    # 2 x 0.558 + 1.046 = 2.162 m: none in 2.0 m, one in 2.2 m
    assert shift(-0.4, 1.0, need=2.162) == 0.0
    assert shift(-0.4, 1.1, need=2.162) == pytest.approx(1.5 - 0.558)


def test_without_an_oncoming_robot_a_robot_like_oneself_stands_in_for_it() -> None:
    from corca_env.policies.corca.rules.keep_left import (
        free_across,
        lane_shift,
        oncoming_combined,
    )

    coming = np.zeros((1, 6), dtype=bool)
    coming[0, r.HEAD_ON] = True
    nb = view(np.array([[4.0, 0.0]]), radius=0.558, body_radius=0.488, rel=coming,
              combined=np.array([1.046]))  # fmt: skip
    assert oncoming_combined(nb, C._replace(lane_range_m=3.0)) == 0.0  # 4 m away: not near
    assert oncoming_combined(nb, C._replace(lane_range_m=5.0)) == pytest.approx(1.046)
    alone = C._replace(lane_range_m=0.0)  # a lane in every corridor
    stand_in = oncoming_combined(view(np.zeros((0, 2)), radius=0.558, body_radius=0.488), alone)
    assert stand_in == pytest.approx(0.558 + 0.488)  # as the robot would see one like itself
    lane = view(np.zeros((0, 2)), position=np.array([0.0, -0.4]), radius=0.558)
    sides = free_across(lane, corridor(1.1), alone)
    assert lane_shift(lane, sides, alone, 2 * 0.558 + stand_in) > 0.0  # 2.2 m: fits


def test_a_lane_needs_the_corridor_to_go_on_ahead() -> None:
    from corca_env.policies.corca.rules.keep_left import corridor_ahead, free_across, in_corridor

    # a 3 m corridor along x from -20 to 0 that opens into a room (walls 6 m apart) beyond x = 0
    walls = np.array([
        [-20.0, -1.5, 0.0, -1.5], [-20.0, 1.5, 0.0, 1.5],
        [0.0, -1.5, 0.0, -3.0], [0.0, 1.5, 0.0, 3.0],
        [0.0, -3.0, 10.0, -3.0], [0.0, 3.0, 10.0, 3.0],
    ])  # fmt: skip
    ahead = C._replace(lane_ahead_m=3.0)

    def at(x: float, c: RuleConstants = ahead) -> tuple[bool, bool]:
        nb = view(np.zeros((0, 2)), position=np.array([x, 0.0]))
        return corridor_ahead(nb, walls, c), in_corridor(nb, free_across(nb, walls, c), walls, c)

    assert at(-10.0) == (True, True)  # deep in the corridor
    assert at(-2.0) == (False, False)  # 2 m before its mouth: the room lies 3 m ahead
    assert at(5.0) == (False, False)  # in the room: 6 m wide, open space
    assert at(-2.0, C._replace(lane_ahead_m=0.0)) == (True, True)  # no look ahead


def test_a_robot_merging_left_waits_for_the_one_in_its_lane_who_is_ahead() -> None:
    from corca_env.policies.corca.rules.keep_left import merge_speed

    rel = np.zeros((1, 6), dtype=bool)
    rel[0, r.SAME_DIRECTION] = True
    combined = np.array([1.05])
    abreast = view(np.array([[0.2, 1.0]]), rel=rel, combined=combined)
    assert merge_speed(abreast, C) == 0.0
    ahead = view(np.array([[1.2, 1.0]]), rel=rel, combined=combined)
    assert merge_speed(ahead, C) == np.inf  # far enough ahead: merge in behind it
    behind = view(np.array([[-0.6, 1.0]]), rel=rel, combined=combined)
    assert merge_speed(behind, C) == np.inf  # I am ahead: I go first
    right = view(np.array([[0.2, -1.0]]), rel=rel, combined=combined)
    assert merge_speed(right, C) == np.inf  # only the robot on the right gives way


def test_compass_convention_is_antisymmetric() -> None:
    rng = np.random.default_rng(0)
    for rel in rng.uniform(-2, 2, (200, 2)):
        if abs(abs(rel[0]) - TH.compass_deadband_m) > 1e-6:
            assert compass_yields(rel, TH.compass_deadband_m) != compass_yields(
                -rel, TH.compass_deadband_m
            )


@pytest.mark.parametrize(("blocker_x", "yields"), [(0.9, True), (-0.9, False)])
def test_blocked_robot_yields_by_the_compass(
    make_observation: Obs, blocker_x: float, yields: bool
) -> None:
    only = {f.name: f.name == "deadlock_recovery" for f in dataclasses.fields(RuleSwitches)}
    policy = CorcaPolicy(CorcaParams.from_dict({"rules": only}))
    obs = pair(
        make_observation, ((0, 0), (0, 0), (5 * np.sign(blocker_x), 0)), ((blocker_x, 0), (0, 0))
    )
    steps = int(TH.block_time_s / obs.dt_s) + 1
    for _ in range(steps):
        policy.desired_velocity(obs)
    assert policy.yielding is yields
    policy.reset(0)
    assert not policy.yielding
    off = CorcaPolicy(CorcaParams.from_dict({"rules": {**only, "deadlock_recovery": False}}))
    for _ in range(steps):
        off.desired_velocity(obs)
    assert not off.yielding


def _steps_until_yield(
    policy: CorcaPolicy, observations: list[RobotObservation], limit_s: float
) -> float:
    """Seconds of cycling through ``observations`` until ``policy`` yields (inf: never)."""
    dt = observations[0].dt_s
    for step in range(int(limit_s / dt)):
        policy.desired_velocity(observations[step % len(observations)])
        if policy.yielding:
            return (step + 1) * dt
    return math.inf


@pytest.mark.parametrize("stuck_time_s", [0.0, 8.0])
def test_a_jittering_standoff_yields_after_the_stuck_time(
    make_observation: Obs, stuck_time_s: float
) -> None:
    """A robot that jitters in place (never slow for ``block_time_s`` in a row) is caught by the
    stuck clock, not by the stand-still test; with the stuck clock off it never yields."""
    only = {f.name: f.name == "deadlock_recovery" for f in dataclasses.fields(RuleSwitches)}
    params = {"rules": only, "thresholds": {"stuck_time_s": stuck_time_s}}
    policy = CorcaPolicy(CorcaParams.from_dict(params))
    jitter = [
        pair(make_observation, ((0, 0), (speed, 0), (5, 0)), ((0.9, 0), (0, 0)))
        for speed in (0.0, 0.2)
    ]
    waited = _steps_until_yield(policy, jitter, 20.0)
    if stuck_time_s == 0.0:
        assert waited == math.inf
    else:
        assert stuck_time_s <= waited <= stuck_time_s + 0.25  # the first step starts the clock


def test_the_stuck_clock_spares_followers_and_robots_making_progress(make_observation: Obs) -> None:
    only = {f.name: f.name == "deadlock_recovery" for f in dataclasses.fields(RuleSwitches)}
    params = CorcaParams.from_dict({"rules": only})
    limit_s = 3 * params.thresholds.stuck_time_s
    leader = [  # the robot ahead drives on the same way: a queue, not a standoff
        pair(make_observation, ((0, 0), (speed, 0), (5, 0)), ((0.9, 0), (0.3, 0)))
        for speed in (0.0, 0.2)
    ]
    assert _steps_until_yield(CorcaPolicy(params), leader, limit_s) == math.inf
    creeping = [  # 0.3 m closer to the goal every 4 s: progress restarts the clock
        pair(make_observation, ((0.3 * (k // 40), 0), (0.2 * (k % 2), 0), (20, 0)),
             ((0.3 * (k // 40) + 0.9, 0), (0, 0)))
        for k in range(int(limit_s / 0.1))
    ]  # fmt: skip
    assert _steps_until_yield(CorcaPolicy(params), creeping, limit_s) == math.inf


def test_params_yaml_registry_and_strict_errors() -> None:
    assert CorcaParams.from_yaml(configs_dir() / "policies" / "corca.yaml") == CorcaParams()
    policy = make_policy("corca", rules={"keep_left": True})
    assert isinstance(policy, Policy) and isinstance(policy, CorcaPolicy)
    assert policy.params.rules.keep_left and policy.params.rules.right_priority
    with pytest.raises(ConfigError, match=r"corca\.rules\.keep_lef.*did you mean 'keep_left'"):
        make_policy("corca", rules={"keep_lef": False})
    with pytest.raises(ConfigError, match=r"corca\.thresholds\.yield_share"):
        make_policy("corca", thresholds={"yield_share": 0.3})
    with pytest.raises(ConfigError, match="right_min_deg"):
        RuleThresholds(right_min_deg=160.0)


def test_a_yielding_robot_pinned_against_a_wall_steps_aside() -> None:
    from corca_env.policies.corca.rules.recovery import yield_direction

    wall_west = np.array([[-0.6, -5.0, -0.6, 5.0]])  # 0.6 m behind a robot whose blocker is east
    blocker = np.array([1.0, 0.0])
    free = yield_direction(np.zeros(2), blocker, np.zeros((0, 4)), 1.5)
    np.testing.assert_allclose(free, [-1.0, 0.0])  # open space: straight away from the blocker
    pinned = yield_direction(np.zeros(2), blocker, wall_west, 1.5)
    np.testing.assert_allclose(pinned, [0.0, -1.0], atol=1e-12)  # away turned left: sideways
    both = np.vstack((wall_west, [[-5.0, -0.6, 5.0, -0.6]]))
    np.testing.assert_allclose(yield_direction(np.zeros(2), blocker, both, 1.5), [0, 1], atol=1e-12)


def corridor(half_width: float) -> np.ndarray:
    """Side walls of an x-aligned corridor, as ``(2, 4)`` segments."""
    return np.array(
        [[-20.0, -half_width, 20.0, -half_width], [-20.0, half_width, 20.0, half_width]]
    )


@pytest.mark.parametrize(
    ("parked_y", "standing", "expected_side"),
    [
        (0.0, True, -1.0),  # centred, robot behind it on its right: pass on the right
        (-0.3, True, 1.0),  # parked right of centre: only the left leaves room
        (0.0, False, -1.0),  # a moving slow robot: overtaken on its right
        (0.3, True, -1.0),  # parked left of centre, robot on its right: stays right
    ],
)
def test_lane_change_side_is_the_rule_side_unless_only_the_other_has_room(
    parked_y: float, standing: bool, expected_side: float
) -> None:
    from corca_env.policies.corca.rules.overtaking import overtake_side

    position, direction = np.array([0.0, -0.1]), np.array([1.0, 0.0])
    rel_pos = np.array([[2.0, parked_y + 0.1]])
    rel = np.zeros((1, 6), dtype=bool)
    rel[0, r.STANDING] = standing
    rel[0, r.SAME_DIRECTION] = not standing
    nb = view(rel_pos, direction=direction, rel=rel, position=position, radius=0.56)
    side = overtake_side(nb, np.array([True]), corridor(1.85))
    assert side == expected_side


@pytest.mark.parametrize(
    ("lanes", "along_m", "squeeze_radius", "expected_side"),
    [
        (True, 0.98, 0.508, 1.0),  # too close to cross in front: no switch, squeeze past
        (True, 0.98, 0.558, -1.0),  # squeeze off: no disc fits on the left, so the right
        (True, 1.5, 0.508, -1.0),  # far enough behind to cross in front of it: the right
        (False, 0.98, 0.508, -1.0),  # no two lanes here: the full disc decides
    ],
)
def test_a_robot_close_behind_a_parked_one_stays_on_its_side_where_the_squeeze_disc_fits(
    lanes: bool, along_m: float, squeeze_radius: float, expected_side: float
) -> None:
    from corca_env.policies.corca.rules.overtaking import overtake_side

    # Parked 0.29 m left of the centre of a 3.7 m corridor: 1.56 m to the left wall, where the
    # full diff disc needs 0.558 + 0.488 + 0.558 = 1.604 m and the squeeze disc 1.504 m.
    rel = np.zeros((1, 6), dtype=bool)
    rel[0, r.STANDING] = True
    nb = view(
        np.array([[along_m, -0.24]]), position=np.array([5.07, 0.53]), radius=0.558,
        squeeze_radius=squeeze_radius, combined=np.array([0.558 + 0.488]), rel=rel,
    )  # fmt: skip
    walls = corridor(1.85)
    assert overtake_side(nb, np.array([True]), walls, True, lanes) == expected_side


def test_a_robot_held_up_ahead_is_not_overtaken_by_its_queueing_peer() -> None:
    rel = np.zeros((1, 6), dtype=bool)
    rel[0, r.SAME_DIRECTION] = rel[0, r.BEHIND] = True
    rel_pos, direction = np.array([[-1.0, 0.0]]), np.array([1.0, 0.0])
    peer = np.array([[0.2, 0.0]])  # creeping up at 0.2 m/s behind a robot standing still
    standing = np.zeros(2)
    slow_view = view(rel_pos, direction=direction, rel=rel, neighbor_vel=peer, velocity=standing)
    assert not overtakers(slow_view, 0.3, C)[0]  # wants 0.3
    fast = np.array([[0.7, 0.0]])
    fast_view = view(rel_pos, direction=direction, rel=rel, neighbor_vel=fast, velocity=standing)
    assert overtakers(fast_view, 0.3, C)[0]


@pytest.mark.parametrize(
    ("drive", "half_gap_m"),
    [
        # diff: the full-speed disc is 0.438 + 0.05 margin + 0.07 tracking margin at 0.7 m/s;
        # at the squeeze speed the tracking margin is 0.02.
        ("diff", 0.53),
        # omni: the full-speed disc is 0.438 + 0.05; at 0.2 m/s it keeps 2/7 of the margin.
        ("omni", 0.47),
    ],
)
def test_a_robot_stopped_short_of_a_narrow_gap_squeezes_through_slower(
    make_observation: Obs, drive: str, half_gap_m: float
) -> None:
    # A passage straight ahead that the full-speed ORCA disc does not fit, the squeeze disc does.
    walls = np.array(
        [[[0.2, half_gap_m], [3.0, half_gap_m]], [[0.2, -half_gap_m], [3.0, -half_gap_m]]]
    )
    obs = make_observation(walls=walls, drive=drive, radius_m=0.438)
    only = {f.name: f.name == "squeeze" for f in dataclasses.fields(RuleSwitches)}
    stuck = CorcaPolicy(CorcaParams.from_dict({"rules": {**only, "squeeze": False}}))
    assert np.hypot(*stuck.desired_velocity(obs)) < TH.block_speed_mps
    policy = CorcaPolicy(CorcaParams.from_dict({"rules": only}))
    for step in range(int(TH.squeeze_time_s / obs.dt_s) + 2):
        velocity = policy.desired_velocity(obs)
        assert velocity[0] > TH.block_speed_mps and abs(velocity[1]) < 1e-9  # straight through
        assert np.hypot(*velocity) <= TH.squeeze_speed_mps + 1e-9
        if step == 0:
            assert policy.state.squeeze_s[0] == TH.squeeze_time_s  # the squeeze lasts


def test_the_squeeze_sheds_only_the_margins_that_scale_with_speed() -> None:
    from corca_env.policies.corca.rules.squeeze import squeeze_margins

    params, radius, limit = CorcaParams(), np.array([0.438]), np.array([0.7])
    margin, clearance = params.orca.safety_margin_m, TH.robot_clearance_m
    kept = TH.squeeze_speed_mps / 0.7
    omni_radii, omni_cuts = squeeze_margins(params, radius, limit, "omni", 0.1)
    np.testing.assert_allclose(omni_radii, 0.438 + margin * kept)
    np.testing.assert_allclose(omni_cuts, clearance * (1 - kept))
    diff_radii, diff_cuts = squeeze_margins(params, radius, limit, "diff", 0.1)
    np.testing.assert_allclose(diff_radii, 0.438 + margin + TH.squeeze_speed_mps * 0.1)
    assert diff_cuts.tolist() == [0.0]
    slow_radii, slow_cuts = squeeze_margins(params, radius, np.array([0.2]), "omni", 0.1)
    assert slow_radii.tolist() == [0.438 + margin]  # at its limit already: nothing to shed
    assert slow_cuts.tolist() == [0.0]
    _, still_cuts = squeeze_margins(params, radius, np.array([0.0]), "omni", 0.1)
    assert still_cuts.tolist() == [0.0]  # a robot capped at standing sheds nothing either


def test_the_lane_change_steepens_only_where_the_slight_angle_would_not_clear_the_target() -> None:
    from corca_env.policies.corca.rules.overtaking import lane_change_angle

    direction, combined, passing = np.array([1.0, 0.0]), np.array([1.0]), np.array([True])
    far = lane_change_angle(
        view(np.array([[3.0, 0.0]]), direction=direction, combined=combined), passing, 1.0, C
    )
    assert far == C.overtake_angle_rad  # 1.2 m aside over 3 m ahead: 22 deg, the slight 30 do
    abreast = np.array([[1.0, 0.45]])  # a parked robot 1 m ahead, 0.45 m to the left
    steep = lane_change_angle(
        view(abreast, direction=direction, combined=combined), passing, 1.0, C
    )
    assert steep == pytest.approx(math.atan2(0.45 + 1.0 + TH.overtake_clearance_m, 1.0))
    right = lane_change_angle(
        view(abreast, direction=direction, combined=combined), passing, -1.0, C
    )
    assert right == pytest.approx(math.atan2(-0.45 + 1.0 + TH.overtake_clearance_m, 1.0))
    beside = lane_change_angle(
        view(np.array([[0.01, 0.5]]), direction=direction, combined=combined), passing, 1.0, C
    )
    assert beside == pytest.approx(math.pi / 2, abs=0.02)  # never more than square to the path


def _narrow(gaps: np.ndarray, width_m: float) -> np.ndarray:
    return gaps[gaps[:, 2] < width_m]


ROOM = [[-5, -3, 5, -3], [5, -3, 5, 3], [5, 3, -5, 3], [-5, 3, -5, -3]]
DOOR = np.array([*ROOM, [0, -3, 0, -0.6], [0, 0.6, 0, 3]], dtype=float)


def test_a_doorway_is_a_passage_and_a_closed_corridor_end_is_not() -> None:
    from corca_env.policies.corca.rules.passage import passages

    narrow = _narrow(passages(DOOR), 2.09)
    assert len(narrow) > 0
    np.testing.assert_allclose(narrow[:, :2], 0.0, atol=1e-12)  # the 1.2 m gap, both ends seen
    np.testing.assert_allclose(narrow[:, 2], 1.2)
    corridor_box = np.array([[-5, -1, 5, -1], [5, -1, 5, 1], [5, 1, -5, 1], [-5, 1, -5, -1]])
    assert len(_narrow(passages(corridor_box.astype(float)), 2.09)) == 0  # its ends are closed


def test_a_robot_coming_out_of_a_doorway_has_priority_over_one_waiting_outside() -> None:
    from corca_env.policies.corca.rules.passage import coming_out, give_way, passages, waits

    gaps = passages(DOOR)
    me = np.array([-1.6, 0.2])  # outside, heading for the door
    rel, vel, combined = np.array([[0.0, 0.0]]) - me, np.array([[-0.5, 0.0]]), np.array([1.05])
    nb = view(rel, position=me, neighbor_vel=vel, combined=combined)
    first = coming_out(nb, gaps, C)
    assert first.tolist() == [True]
    shares = np.full(1, 0.5)
    give_way(shares, first)
    assert shares.tolist() == [1.0] and waits(nb, first)  # all of the avoidance, and it waits
    going_in = view(rel, position=me, neighbor_vel=-vel, combined=combined)
    assert not coming_out(going_in, gaps, C).any()  # moving away from me: no priority
    both_at = view(np.array([[0.5, 0.0]]), position=np.array([-0.3, 0.0]), neighbor_vel=vel,
                   combined=combined)  # fmt: skip
    assert not coming_out(both_at, gaps, C).any()  # I am at the passage too: ORCA as usual
    wide = view(rel, position=me, neighbor_vel=vel, combined=np.array([0.55]))
    assert not coming_out(wide, gaps, C).any()  # small robots pass abreast: no passage


def test_passage_priority_changes_nothing_on_a_map_without_a_passage() -> None:
    import corca_env
    from corca_env.policies.team import make_team, policy_seeds

    def actions(on: bool) -> list[bytes]:
        env = corca_env.parallel_env("corridor_headon")
        env.reset(seed=4)
        team = make_team("corca", rules={"passage_priority": on})
        team.reset(dict(zip(env.agents, policy_seeds(4, len(env.agents)), strict=True)))
        out = []
        for _ in range(150):
            act = team.act_batch(env.observation_batch())
            out.append(act.tobytes())
            env.step_array(act)
        return out

    assert actions(True) == actions(False)
