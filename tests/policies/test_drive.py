"""velocity_to_action on both drives, and the diff tracking-error bound."""

import math
from collections.abc import Callable

import numpy as np
import pytest

from corca_env.data_types import RobotObservation
from corca_env.policies.drive import tracking_error_bound, velocity_to_action

Obs = Callable[..., RobotObservation]


@pytest.mark.parametrize(
    ("heading", "velocity", "expected"),
    [
        (0.0, (0.35, 0.0), (0.5, 0.0)),
        (math.pi / 2, (0.0, 0.35), (0.5, 0.0)),
        (math.pi / 2, (0.35, 0.0), (0.0, -0.5)),
        (math.pi, (0.0, 0.7), (0.0, -1.0)),
        (0.0, (1.4, 0.0), (1.0, 0.0)),
        (0.0, (0.7, 0.7), (math.sqrt(0.5), math.sqrt(0.5))),
    ],
)
def test_omni_rotates_into_the_body_frame_and_clips_to_the_unit_disc(
    make_observation: Obs, heading: float, velocity: tuple, expected: tuple
) -> None:
    obs = make_observation(drive="omni", heading_rad=heading)
    assert velocity_to_action(velocity, obs) == pytest.approx(expected, abs=1e-12)


def test_diff_drives_straight_when_aligned(make_observation: Obs) -> None:
    obs = make_observation(drive="diff")
    assert velocity_to_action((0.35, 0.0), obs) == pytest.approx((0.5, 0.0))


def test_diff_slows_by_the_cosine_and_turns_over_two_steps(make_observation: Obs) -> None:
    obs = make_observation(drive="diff", heading_rad=0.2)
    err = math.radians(30.0)
    u = 0.7 * np.array([math.cos(0.2 + err), math.sin(0.2 + err)])
    expected_turn = err / (2 * 0.1) / 4.0
    assert velocity_to_action(u, obs) == pytest.approx((math.cos(err), expected_turn))


def test_diff_turn_rate_is_clipped(make_observation: Obs) -> None:
    obs = make_observation(drive="diff", max_turn_rate_radps=1.0)
    action = velocity_to_action((0.5, 0.5), obs)
    assert action == pytest.approx((0.5 / 0.7, 1.0))


@pytest.mark.parametrize(("angle", "turn"), [(math.pi / 2, 1.0), (-math.pi / 2, -1.0)])
def test_diff_turns_in_place_beyond_sixty_degrees(
    make_observation: Obs, angle: float, turn: float
) -> None:
    obs = make_observation(drive="diff")
    u = 0.7 * np.array([math.cos(angle), math.sin(angle)])
    assert velocity_to_action(u, obs) == pytest.approx((0.0, turn))


def test_diff_zero_velocity_stops(make_observation: Obs) -> None:
    assert velocity_to_action((0.0, 0.0), make_observation(drive="diff")).tolist() == [0.0, 0.0]


def test_unknown_drive_is_rejected(make_observation: Obs) -> None:
    with pytest.raises(ValueError, match="drive='legs'"):
        velocity_to_action((0.1, 0.0), make_observation(drive="legs"))


def test_tracking_error_bound_is_one_step_at_full_speed() -> None:
    assert tracking_error_bound(0.7, 0.1) == pytest.approx(0.07)


def test_one_step_of_the_diff_controller_stays_within_the_bound(make_observation: Obs) -> None:
    rng = np.random.default_rng(0)
    dt, bound = 0.1, tracking_error_bound(0.7, 0.1)
    worst = 0.0
    for _ in range(2000):
        heading = rng.uniform(-math.pi, math.pi)
        u = rng.uniform(-0.7, 0.7, 2)
        u *= min(1.0, 0.7 / np.hypot(*u))
        obs = make_observation(drive="diff", heading_rad=heading, max_turn_rate_radps=1.7)
        a0, a1 = velocity_to_action(u, obs)
        v, w = a0 * 0.7, a1 * 1.7
        if abs(w) > 1e-12:  # exact unicycle motion over the step
            dx = v / w * (math.sin(heading + w * dt) - math.sin(heading))
            dy = -v / w * (math.cos(heading + w * dt) - math.cos(heading))
        else:
            dx, dy = v * dt * math.cos(heading), v * dt * math.sin(heading)
        worst = max(worst, math.hypot(dx - u[0] * dt, dy - u[1] * dt))
    assert worst <= bound + 1e-12


def test_diff_turns_no_faster_than_it_can_brake_to_the_wanted_heading(
    make_observation: Obs,
) -> None:
    accel = math.radians(90.0)  # the Pioneer's turn-acceleration bound
    obs = make_observation(drive="diff", max_turn_rate_radps=math.radians(100.0))
    braking = make_observation(
        drive="diff", max_turn_rate_radps=math.radians(100.0), max_turn_accel_radps2=accel
    )
    for err in (0.05, 0.3, 1.0, 2.5):
        u = (0.5 * math.cos(err), 0.5 * math.sin(err))
        free_turn = min(err / 0.2, math.radians(100.0)) / math.radians(100.0)
        assert velocity_to_action(u, obs)[1] == pytest.approx(free_turn)
        capped = min(free_turn, math.sqrt(2 * accel * err) / math.radians(100.0))
        assert velocity_to_action(u, braking)[1] == pytest.approx(capped)
    # 0.3 rad to go at most at 0.97 rad/s, not the 1.5 rad/s that err / (2 dt) asks for
    turn = velocity_to_action((math.cos(0.3), math.sin(0.3)), braking)[1] * math.radians(100.0)
    assert turn == pytest.approx(math.sqrt(2 * accel * 0.3)) and turn < 0.3 / 0.2
