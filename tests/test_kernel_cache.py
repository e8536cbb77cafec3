"""The package's numba cache is keyed by its whole source, so a changed callee is never stale."""

import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from corca_env import kernel_cache


def test_the_key_follows_contents_not_times(tmp_path: Path) -> None:
    (tmp_path / "a.py").write_text("x = 1\n")
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "b.py").write_text("y = 1\n")
    key = kernel_cache.source_key(tmp_path)
    os.utime(tmp_path / "a.py", (1, 1))
    assert kernel_cache.source_key(tmp_path) == key  # touched, not changed
    (tmp_path / "sub" / "b.py").write_text("y = 2\n")
    assert kernel_cache.source_key(tmp_path) != key


def test_the_package_kernels_are_cached_in_the_keyed_folder() -> None:
    from corca_env.policies.corca.kernel import team_step

    folder = kernel_cache.directory()
    assert Path(team_step._cache._cache_path).is_relative_to(folder)
    assert folder.name == f"{kernel_cache.PREFIX}{kernel_cache.source_key()}"


def test_only_the_newest_older_folders_are_kept(tmp_path: Path) -> None:
    current = tmp_path / f"{kernel_cache.PREFIX}now"
    older = [tmp_path / f"{kernel_cache.PREFIX}{k}" for k in range(kernel_cache.KEEP + 2)]
    for age, folder in enumerate(older):
        folder.mkdir()
        os.utime(folder, (time.time() - 100 * age, time.time() - 100 * age))
    (tmp_path / "unrelated").mkdir()
    kernel_cache._prune(current)
    kept = sorted(p.name for p in tmp_path.iterdir())
    assert kept == sorted([f.name for f in older[: kernel_cache.KEEP]] + ["unrelated"])


CALLER = """
import sys
from pathlib import Path
from corca_env import kernel_cache
sys.path.insert(0, {pkg!r})
{configure}
from demo.caller import twice
print(twice())
"""


@pytest.mark.parametrize("keyed", [True, False])
def test_an_edited_callee_module_is_recompiled(tmp_path: Path, keyed: bool) -> None:
    """With numba's own cache a caller in one file keeps its stale callee from another file."""
    demo = tmp_path / "pkg" / "demo"
    demo.mkdir(parents=True)
    (demo / "__init__.py").write_text("")
    (demo / "callee.py").write_text(
        "from numba import njit\n\n@njit(cache=True)\ndef value():\n    return 1\n"
    )
    (demo / "caller.py").write_text(
        textwrap.dedent(
            """
            from numba import njit
            from demo.callee import value

            @njit(cache=True)
            def twice():
                return 2 * value()
            """
        )
    )
    pkg = str(tmp_path / "pkg")
    configure = f"kernel_cache.configure(Path({pkg!r}) / 'demo')" if keyed else ""
    script = CALLER.format(pkg=pkg, configure=configure)
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}

    def run() -> str:
        done = subprocess.run(
            [sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True
        )
        return done.stdout.strip()

    assert run() == "2"
    (demo / "callee.py").write_text(
        "from numba import njit\n\n@njit(cache=True)\ndef value():\n    return 5\n"
    )
    assert run() == ("10" if keyed else "2")  # numba's own cache: the old callee
