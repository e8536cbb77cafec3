import subprocess
import sys
from pathlib import Path

import corca_env

PACKAGE = Path(corca_env.__file__).resolve().parent


def test_only_the_training_package_imports_sb3_or_torch():
    offenders = [
        str(path.relative_to(PACKAGE))
        for path in PACKAGE.rglob("*.py")
        if "training" not in path.parts
        and any(
            line.strip().startswith((f"import {m}", f"from {m}"))
            for line in path.read_text(encoding="utf-8").splitlines()
            for m in ("torch", "stable_baselines3")
        )
    ]
    assert offenders == []


def test_env_workers_and_the_single_agent_view_load_without_torch():
    code = (
        "import sys, corca_env, corca_env.training, corca_env.training.copies; "
        "corca_env.gym_env('crossing', others='goal_seek'); "
        "assert 'torch' not in sys.modules and 'stable_baselines3' not in sys.modules"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
