"""Properties of ORCA's answer on arbitrary scenes (hypothesis)."""

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from corca_env.policies.orca import ObstacleSet, OrcaParams, compute_velocity
from corca_env.policies.orca.linear_program import linear_program2
from corca_env.policies.orca.velocity import compute_lines

coord = st.floats(-4.0, 4.0, allow_nan=False)
speed = st.floats(-1.5, 1.5, allow_nan=False)
neighbor = st.tuples(coord, coord, speed, speed, st.floats(0.1, 0.6))


@st.composite
def scenes(draw: st.DrawFn) -> dict:
    walls = draw(st.lists(st.tuples(coord, coord, coord, coord), max_size=2))
    segments = np.array(walls, dtype=np.float64).reshape(-1, 2, 2)
    assume(all(np.hypot(*(s[1] - s[0])) > 1e-3 for s in segments))
    return {
        "position": np.array([draw(coord), draw(coord)]),
        "velocity": np.array([draw(speed), draw(speed)]),
        "pref_velocity": np.array([draw(speed), draw(speed)]) * 1.5,
        "radius": draw(st.floats(0.1, 0.6)),
        "max_speed": draw(st.floats(0.1, 1.5)),
        "neighbors": np.array(draw(st.lists(neighbor, max_size=10))).reshape(-1, 5),
        "obstacles": ObstacleSet.from_segments(segments),
        "params": OrcaParams(
            max_neighbors=draw(st.integers(0, 10)),
            time_horizon=draw(st.floats(0.2, 5.0)),
            time_horizon_obst=draw(st.floats(0.2, 5.0)),
        ),
        "time_step": draw(st.floats(0.02, 0.5)),
    }


@settings(max_examples=300, deadline=None)
@given(scenes())
def test_new_velocity_respects_the_speed_limit(scene: dict) -> None:
    v = compute_velocity(**scene)
    assert np.isfinite(v).all()
    assert np.hypot(*v) <= scene["max_speed"] * (1 + 1e-8)  # float64 rounding of LP3


@settings(max_examples=300, deadline=None)
@given(scenes())
def test_every_half_plane_holds_when_the_program_is_feasible(scene: dict) -> None:
    v = compute_velocity(**scene)
    lines, _ = compute_lines(**{k: x for k, x in scene.items() if k != "pref_velocity"})
    pref = scene["pref_velocity"]
    fail, _, _ = linear_program2(lines, scene["max_speed"], pref[0], pref[1], False)
    assume(fail == len(lines))
    violation = lines[:, 2] * (lines[:, 1] - v[1]) - lines[:, 3] * (lines[:, 0] - v[0])
    assert (violation <= 1e-9).all(), violation.max()
