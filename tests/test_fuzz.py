"""Seeded fuzzing: malformed configs and actions give only documented errors, never aborts."""

import subprocess
import sys
import warnings

import numpy as np

import corca_env
from corca_env.config import ConfigError
from corca_env.envs.actions import validate_action_dict
from corca_env.scenarios import scenario_names
from corca_env.scenarios.registry import BUILDERS
from corca_env.scenarios.spec import points_in_polygon

BAD = [
    None, True, False, "1", b"1", "", -1, 0, 1, 2, 3, 7, 10**400, -(10**400), -0.0, 0.0, 1e-300,
    5e-324, 1e308, -1e308, float("nan"), float("inf"), -float("inf"), 0.5, 2.5, 1e6, [], {}, [1],
    np.int64(3), np.float32(0.3), np.bool_(True), 1j,
]  # fmt: skip
PARAMS = {
    "antipodal": ["num_robots", "radius_m", "jitter_m", "wall_margin_m", "duration_s"],
    "corridor_headon": ["num_robots", "width_m", "length_m", "row_spacing_m", "jitter_m"],
    "overtaking": ["num_robots", "width_m", "spacing_m", "slow_speed_mps", "jitter_m"],
    "crossing": ["num_robots", "arm_width_m", "arm_length_m", "first_offset_m", "spacing_m"],
    "doorway": ["num_robots", "gap_m", "room_width_m", "room_height_m", "jitter_m"],
    "random_arena": ["num_robots", "side_m", "clearance_m"],
    "roaming": ["num_robots", "waypoints", "side_m", "ring_radius_m", "jitter_m"],
}
TOP = {
    "goal_tolerance_m": None, "duration_s": None, "max_cycles": None, "finish_mode": None,
    "sonar": ["range_max_m", "cone_rays", "noise_std_m"], "perception": ["range_m"],
    "observation": ["neighbors", "frame_stack"], "monitor": ["t_halt_s"],
}  # fmt: skip
SAFE_BAD = [v for v in BAD if not (isinstance(v, int) and not isinstance(v, bool) and v > 10**6)]


def _case(rng: np.random.Generator) -> tuple[str, dict, dict]:
    name = sorted(BUILDERS)[rng.integers(len(BUILDERS))]
    scenario = name if name in scenario_names() else "antipodal"
    params: dict = {}
    overrides: dict = {}
    for _ in range(rng.integers(1, 3)):
        key = PARAMS[name][rng.integers(len(PARAMS[name]))]
        params[key] = BAD[rng.integers(len(BAD))]
    if rng.random() < 0.3:
        top = sorted(TOP)[rng.integers(len(TOP))]
        value = SAFE_BAD[rng.integers(len(SAFE_BAD))]
        fields = TOP[top]
        overrides[top] = value if fields is None else {fields[rng.integers(len(fields))]: value}
    return scenario, params, overrides


def _inside(env: corca_env.CorcaParallelEnv) -> bool:
    spec = env.spec
    points = np.concatenate((spec.starts[:, :2], spec.waypoints.reshape(-1, 2)))
    return bool(spec.free_space is not None and points_in_polygon(points, spec.free_space).all())


def test_malformed_configs() -> None:
    rng = np.random.default_rng(2024)
    accepted = 0
    for k in range(1000):
        scenario, params, overrides = _case(rng)
        if any(k == "num_robots" and isinstance(v, int) and v > 64 for k, v in params.items()):
            params["num_robots"] = 8  # large fleets are slow, not malformed
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                env = corca_env.parallel_env(scenario, scenario_params=params, **overrides)
                env.reset(seed=int(rng.integers(1000)))
        except (ConfigError, ValueError, TypeError) as err:
            assert str(err), (scenario, params, overrides)
            continue
        accepted += 1
        assert _inside(env), (scenario, params, overrides)
    assert accepted > 50  # the fuzzing also reaches valid layouts


def test_malformed_actions() -> None:
    rng = np.random.default_rng(7)
    live = [f"robot_{i}" for i in range(4)]
    bad = [*BAD, [0.5], [0.5, "x"], [0.5, 0.5, 0.5], np.zeros(3), np.array(["a", "b"]), [[0, 0]]]
    for _ in range(300):
        actions = {a: rng.uniform(-1, 1, 2) for a in live}
        for _ in range(rng.integers(1, 3)):
            choice = rng.integers(3)
            if choice == 0:
                actions[live[rng.integers(4)]] = bad[rng.integers(len(bad))]
            elif choice == 1:
                actions.pop(live[rng.integers(4)], None)
            else:
                actions["robot_9"] = [0.0, 0.0]
        try:
            out = validate_action_dict(actions, live)
        except ValueError as err:
            assert "robot_" in str(err)
            continue
        assert out.dtype == np.float64 and np.isfinite(out).all()


RISKY = """
import corca_env
from corca_env.config import ConfigError
cases = [{"width_m": 5e-324}, {"length_m": 1e-300}, {"mass_kg": 5e-324}, {"mass_kg": 1e300},
         {"width_m": 1e300}, {"max_speed_mps": 1e300}, {"max_accel_mps2": 1e-300}]
for robot in cases:
    try:
        corca_env.parallel_env("crossing", robot=robot).reset(seed=0)
    except ConfigError:
        pass
for sim in [{"dt_s": 1e-300}, {"dt_s": 10.0}, {"substeps": 10**9}]:
    try:
        corca_env.parallel_env("crossing", sim=sim).reset(seed=0)
    except ConfigError:
        pass
print("survived")
"""


def test_risky_physics_values_do_not_abort_the_process() -> None:
    done = subprocess.run(
        [sys.executable, "-c", RISKY], capture_output=True, text=True, timeout=120, check=False
    )
    assert done.returncode == 0 and "survived" in done.stdout, done.stderr[-2000:]
