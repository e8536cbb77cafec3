"""What produced a report: the interpreter, the platform, the numeric libraries and the checkout.

The reference policies are deterministic given the seed, but only for the same arithmetic:
another numpy, numba (with its llvmlite) or pymunk release may round a last bit differently,
and in a chaotic multi-robot episode that grows into another trajectory. A report folder
therefore records the software that wrote its episodes (``environment.json``), so that a number
can be reproduced with the same versions or a difference traced to them.
"""

from __future__ import annotations

import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path
from typing import Any

PACKAGES = (
    "corca_env", "numpy", "numba", "llvmlite", "pymunk", "gymnasium", "pettingzoo",
    "torch", "stable-baselines3", "ray",
)  # fmt: skip
"""The distributions whose versions a report records (``None``: not installed)."""

SOURCE = Path(__file__).resolve().parents[2]
"""The folder above the package: a git checkout when corca_env runs from source."""


def _version(name: str) -> str | None:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return None


def _git(*args: str) -> str | None:
    """Output of a git command in :data:`SOURCE`, or ``None`` (no git, not a checkout)."""
    try:
        done = subprocess.run(
            ("git", *args), cwd=SOURCE, capture_output=True, text=True, timeout=10, check=True
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout.strip()


def checkout() -> dict[str, Any] | None:
    """The git commit corca_env runs from and whether its tracked files differ from it.

    ``None`` when the package does not run from a git checkout (an installed wheel);
    ``modified`` is ``None`` when git cannot tell.
    """
    if not (SOURCE / ".git").exists():
        return None
    commit = _git("rev-parse", "HEAD")
    if commit is None:
        return None
    status = _git("status", "--porcelain", "--untracked-files=no", "--", "corca_env")
    return {"commit": commit, "modified": None if status is None else bool(status)}


def compile_target() -> dict[str, Any]:
    """The CPU numba compiles the kernels for, and whether it vectorizes math with Intel SVML.

    numba calls the C library's math functions unless SVML (the ``icc_rt`` package) is
    installed; SVML's results may differ in the last bit.
    """
    import numba
    from llvmlite import binding  # numba's code generator, installed with it

    svml = bool(getattr(numba.config, "USING_SVML", False))
    return {"cpu": str(binding.get_host_cpu_name()), "svml": svml}


def environment_info() -> dict[str, Any]:
    """The software that computes an episode: versions, platform and checkout (JSON-ready)."""
    return {
        "python": platform.python_version(),
        "implementation": sys.implementation.name,
        "platform": platform.platform(),
        "machine": platform.machine(),
        "compile_target": compile_target(),
        "packages": {name: _version(name) for name in PACKAGES},
        "checkout": checkout(),
    }
