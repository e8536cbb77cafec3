"""Episodes must not depend on which SIMD code numpy picks for this CPU.

numpy dispatches some float64 functions (``arctan2``, ``exp``, ``log``, ``power``, ...) to
CPU-specific kernels; on an AVX-512 machine their last bit can differ from an AVX2 machine's,
and one bit in a start heading is another episode under sonar perception. So the package uses
``math`` (or numba, which calls the C library) for them, and the same seeds must give the same
episodes with numpy's AVX-512 kernels switched off (``NPY_DISABLE_CPU_FEATURES``).
"""

import ast
import os
import subprocess
import sys
from pathlib import Path

import corca_env

PACKAGE = Path(corca_env.__file__).resolve().parent
DISPATCHED = {
    "arctan2", "arctan", "arcsin", "arccos", "tan", "exp", "exp2", "expm1", "log", "log2",
    "log10", "log1p", "power", "float_power", "cbrt",
}  # fmt: skip
"""numpy functions with CPU-specific float64 kernels (sin, cos, sqrt and hypot agree)."""

AVX512_OFF = "X86_V4 AVX512_ICL AVX512_SPR AVX512_SKX AVX512_CLX AVX512_CNL"
"""numpy's AVX-512 dispatch targets, by their names in numpy 1.x and 2.x (unknown ones: ignored)."""

PROBE = r"""
import hashlib
import numpy as np
import corca_env
from corca_env.policies.team import make_team

digest = hashlib.sha256()
for scenario in ("antipodal_jittered", "roaming", "random_arena", "doorway"):
    for seed in range(3):
        env = corca_env.parallel_env(scenario, perception={"model": "sonar"}, max_cycles=60)
        env.reset(seed=seed)
        team = make_team("orca")
        team.reset({a: 0 for a in env.agents})
        digest.update(env.core.poses.tobytes())
        while env.agents:
            env.step_array(team.act_batch(env.observation_batch()))
            digest.update(env.core.poses.tobytes())
            digest.update(env.core.neighbors.table.tobytes())
print(digest.hexdigest())
"""


def _digest(extra_env: dict[str, str]) -> str:
    env = {**os.environ, **extra_env}
    done = subprocess.run(
        [sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, check=True
    )
    return done.stdout.strip()


def test_no_cpu_dispatched_numpy_math_in_the_package() -> None:
    found = []
    for path in PACKAGE.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if (
                isinstance(node, ast.Attribute)
                and node.attr in DISPATCHED
                and isinstance(node.value, ast.Name)
                and node.value.id in {"np", "numpy"}
            ):
                found.append(f"{path.relative_to(PACKAGE)}:{node.lineno} np.{node.attr}")
    assert not found, f"use math.* or a numba kernel instead: {found}"


def test_sonar_episodes_do_not_depend_on_numpy_simd_dispatch() -> None:
    """Poses and estimated neighbours of short sonar episodes, with and without AVX-512 kernels.

    On a CPU without AVX-512 both runs take the same kernels; on one with it (where a start
    heading from ``np.arctan2`` was one bit off) this is the cross-machine check.
    """
    assert _digest({}) == _digest({"NPY_DISABLE_CPU_FEATURES": AVX512_OFF})
