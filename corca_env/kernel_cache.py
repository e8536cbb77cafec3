"""Numba's on-disk cache of this package's kernels, in a folder named after its source.

numba (``cache=True``) checks a cached kernel against its own source file only, so a kernel that
calls functions of other modules keeps running their old code after those modules change.
corca_env composes its kernels across modules (C-ORCA's team step calls every rule module), so
its kernels are cached in a folder keyed by a hash of all of its own source files: any edit
anywhere in the package gives a fresh folder and one full compile, and the same source always
finds its kernels again. Other code's numba caches are left where numba puts them.
"""

from __future__ import annotations

import hashlib
import os
import shutil
from pathlib import Path
from typing import Any

from numba.core import caching

PACKAGE = Path(__file__).resolve().parent
"""The package's source folder (the files the key is made of)."""

PREFIX = "corca_env-kernels-"
"""Name prefix of the keyed cache folders."""

KEEP = 3
"""Older keyed folders kept beside the current one (earlier source states); the rest go."""


def source_key(root: Path = PACKAGE) -> str:
    """A hash of every ``*.py`` file under ``root``: their paths and contents, not their times."""
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        digest.update(path.relative_to(root).as_posix().encode())
        digest.update(b"\0")
        digest.update(path.read_bytes())
        digest.update(b"\0")
    return digest.hexdigest()[:16]


def directory(root: Path = PACKAGE) -> Path:
    """The cache folder of ``root``'s current source.

    In ``NUMBA_CACHE_DIR`` when that is set, else beside the sources (``__pycache__``) when they
    are writable, else in ``~/.cache/corca_env``.
    """
    user = os.environ.get("NUMBA_CACHE_DIR")
    if user:
        base = Path(user)
    elif os.access(root, os.W_OK):
        base = root / "__pycache__"
    else:
        base = Path.home() / ".cache" / "corca_env"
    return base / f"{PREFIX}{source_key(root)}"


def _prune(current: Path) -> None:
    """Delete all but the :data:`KEEP` newest keyed folders beside ``current``."""
    if not current.parent.is_dir():
        return
    others = [p for p in current.parent.glob(f"{PREFIX}*") if p.is_dir() and p != current]
    others.sort(key=lambda p: p.stat().st_mtime, reverse=True)
    for stale in others[KEEP:]:
        shutil.rmtree(stale, ignore_errors=True)


def _locator(root: Path, folder: Path) -> type:
    """A numba cache locator for the functions defined under ``root``, caching in ``folder``."""

    class KeyedLocator(caching._SourceFileBackedLocatorMixin, caching._CacheLocator):
        """numba's source-file locator, with the cache in the keyed folder."""

        def __init__(self, py_func: Any, py_file: str) -> None:
            self._py_file = py_file
            self._lineno = py_func.__code__.co_firstlineno
            self._cache_path = str(folder / self.get_suitable_cache_subpath(py_file))

        def get_cache_path(self) -> str:
            return self._cache_path

        @classmethod
        def from_function(cls, py_func: Any, py_file: str) -> Any:
            if not Path(py_file).resolve().is_relative_to(root):
                return None  # not ours: numba's own locators decide
            return super().from_function(py_func, py_file)  # None where not writable

    return KeyedLocator


def configure(root: Path = PACKAGE) -> Path:
    """Cache the kernels defined under ``root`` in :func:`directory` (before any is defined).

    numba picks a function's cache place when the function is decorated, so this runs first
    thing in ``corca_env/__init__.py``. Where the folder cannot be written, numba's own
    locators take over (an installed, read-only package does not change its source).
    """
    folder = directory(root)
    impl = vars(caching).get("CacheImpl") or vars(caching)["_CacheImpl"]  # (older numba)
    locators = impl._locator_classes
    locators[:] = [c for c in locators if getattr(c, "__name__", "") != "KeyedLocator"]
    locators.insert(0, _locator(root, folder))
    _prune(folder)
    return folder
