"""Atomic file writes: a file is complete or absent, never half-written."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def publish(temp: str | Path, target: str | Path) -> None:
    """Give a finished temporary file the usual permissions and move it onto ``target``."""
    os.chmod(temp, 0o666 & ~_umask())
    os.replace(temp, target)


def atomic_write(path: str | Path, data: str | bytes) -> None:
    """Write ``data`` to a temporary file beside ``path``, then move it into place."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    handle, temp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(data.encode("utf-8") if isinstance(data, str) else data)
            stream.flush()
            os.fsync(stream.fileno())
        publish(temp, target)
    except BaseException:
        Path(temp).unlink(missing_ok=True)
        raise
