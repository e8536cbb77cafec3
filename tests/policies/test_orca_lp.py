"""Each case of RVO2's three linear programs on hand-made lines with known answers."""

import math

import numpy as np
import pytest

from corca_env.policies.orca.linear_program import (
    linear_program1,
    linear_program2,
    linear_program3,
)

# Rows (point_x, point_y, direction_x, direction_y); permitted: left of the directed line.
Y_AT_LEAST_1 = (0.0, 1.0, 1.0, 0.0)
Y_AT_LEAST_1_5 = (0.0, 1.5, 1.0, 0.0)
Y_AT_MOST_1 = (0.0, 1.0, -1.0, 0.0)
X_AT_MOST_1 = (1.0, 0.0, 0.0, 1.0)
X_AT_MOST_0_5 = (0.5, 0.0, 0.0, 1.0)


def lines(*rows: tuple[float, float, float, float]) -> np.ndarray:
    return np.array(rows, dtype=np.float64)


def test_lp1_closest_point_on_the_line() -> None:
    ok, x, y = linear_program1(lines(Y_AT_LEAST_1), 0, 2.0, 0.5, 0.0, False)
    assert ok and (x, y) == pytest.approx((0.5, 1.0))


def test_lp1_closest_point_clipped_by_the_speed_disc() -> None:
    ok, x, y = linear_program1(lines(Y_AT_LEAST_1), 0, 2.0, 5.0, 0.0, False)
    assert ok and (x, y) == pytest.approx((math.sqrt(3.0), 1.0))


@pytest.mark.parametrize(("opt_x", "expected_x"), [(1.0, math.sqrt(3.0)), (-1.0, -math.sqrt(3.0))])
def test_lp1_direction_optimization_takes_the_extreme(opt_x: float, expected_x: float) -> None:
    ok, x, y = linear_program1(lines(Y_AT_LEAST_1), 0, 2.0, opt_x, 0.0, True)
    assert ok and (x, y) == pytest.approx((expected_x, 1.0))


def test_lp1_line_outside_the_speed_disc_is_infeasible() -> None:
    ok, _, _ = linear_program1(lines((0.0, 3.0, 1.0, 0.0)), 0, 2.0, 0.0, 0.0, False)
    assert not ok


def test_lp1_earlier_line_bounds_the_interval() -> None:
    ok, x, y = linear_program1(lines(X_AT_MOST_1, Y_AT_LEAST_1), 1, 2.0, 1.5, 0.0, False)
    assert ok and (x, y) == pytest.approx((1.0, 1.0))


def test_lp1_parallel_opposite_lines_without_overlap_are_infeasible() -> None:
    ok, _, _ = linear_program1(lines(Y_AT_MOST_1, Y_AT_LEAST_1_5), 1, 2.0, 0.0, 0.0, False)
    assert not ok


def test_lp1_parallel_line_that_keeps_the_whole_line_is_ignored() -> None:
    ok, x, y = linear_program1(lines(Y_AT_LEAST_1, Y_AT_LEAST_1_5), 1, 2.0, 0.3, 0.0, False)
    assert ok and (x, y) == pytest.approx((0.3, 1.5))


def test_lp2_unconstrained_optimum_inside_and_outside_the_disc() -> None:
    empty = np.zeros((0, 4))
    assert linear_program2(empty, 2.0, 0.5, -0.5, False) == (0, 0.5, -0.5)
    fail, x, y = linear_program2(empty, 2.0, 3.0, 4.0, False)
    assert fail == 0 and (x, y) == pytest.approx((1.2, 1.6))


def test_lp2_direction_optimization_starts_on_the_disc() -> None:
    fail, x, y = linear_program2(lines(Y_AT_LEAST_1), 2.0, 0.0, -1.0, True)
    assert fail == 1 and (x, y) == pytest.approx((-math.sqrt(3.0), 1.0))


def test_lp2_feasible_returns_the_closest_feasible_velocity() -> None:
    fail, x, y = linear_program2(lines(Y_AT_LEAST_1, X_AT_MOST_1), 2.0, 1.5, 0.0, False)
    assert fail == 2 and (x, y) == pytest.approx((1.0, 1.0))


def test_lp2_keeps_an_already_feasible_preferred_velocity() -> None:
    assert linear_program2(lines(Y_AT_LEAST_1, X_AT_MOST_1), 2.0, 0.5, 1.5, False) == (2, 0.5, 1.5)


def test_lp2_infeasible_reports_the_failing_line_and_the_result_before_it() -> None:
    fail, x, y = linear_program2(lines(Y_AT_MOST_1, Y_AT_LEAST_1_5), 2.0, 0.0, 0.0, False)
    assert (fail, x, y) == (1, 0.0, 0.0)


def test_lp3_minimizes_the_largest_violation() -> None:
    rows = lines(Y_AT_MOST_1, Y_AT_LEAST_1_5)
    x, y = linear_program3(rows, 0, 1, 2.0, 0.0, 0.0)
    # Both lines are broken by 0.25 at y = 1.25; along that bisector LP3 goes furthest into
    # the last line's normal direction, ending on the speed disc.
    assert y == pytest.approx(1.25)
    assert math.hypot(x, y) == pytest.approx(2.0)


def test_lp3_keeps_obstacle_lines_hard() -> None:
    rows = lines(X_AT_MOST_0_5, Y_AT_MOST_1, Y_AT_LEAST_1_5)
    fail, rx, ry = linear_program2(rows, 2.0, 0.0, 0.0, False)
    assert fail == 2
    x, y = linear_program3(rows, 1, fail, 2.0, rx, ry)
    assert (x, y) == pytest.approx((0.5, 1.25))


@pytest.mark.parametrize("seed", range(20))
def test_lp3_beats_every_grid_point_of_the_speed_disc(seed: int) -> None:
    rng = np.random.default_rng(seed)
    fail = rows_count = 5
    while fail == rows_count:  # draw until the lines leave no feasible velocity
        angle = rng.uniform(0.0, 2.0 * np.pi, rows_count)
        points = rng.uniform(-1.5, 1.5, (rows_count, 2))
        rows = np.column_stack([points, np.cos(angle), np.sin(angle)])
        fail, rx, ry = linear_program2(rows, 1.0, 0.0, 0.0, False)
    x, y = linear_program3(rows, 0, fail, 1.0, rx, ry)
    assert math.hypot(x, y) <= 1.0 + 1e-12
    gx, gy = np.meshgrid(np.linspace(-1, 1, 201), np.linspace(-1, 1, 201))
    inside = gx**2 + gy**2 <= 1.0
    grid = np.column_stack([gx[inside], gy[inside]])
    worst = np.max(
        rows[None, :, 2] * (rows[None, :, 1] - grid[:, 1:2])
        - rows[None, :, 3] * (rows[None, :, 0] - grid[:, 0:1]),
        axis=1,
    )
    assert _worst(rows, x, y) <= worst.min() + 1e-9


def _worst(rows: np.ndarray, x: float, y: float) -> float:
    return float(np.max(rows[:, 2] * (rows[:, 1] - y) - rows[:, 3] * (rows[:, 0] - x)))
