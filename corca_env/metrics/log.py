"""Episode logs: a header line (setup, thresholds), then one JSON line per :class:`StepRecord`.

A log ending in ``.gz`` is gzip-compressed. Files are written to a temporary file next to the
target and moved into place with :func:`os.replace` on success, so a log is complete or absent.
Floats are written with Python's shortest round-trip repr (NaN as ``NaN``), so replaying a log
with :func:`recompute` reproduces the online metrics exactly. Version 2 added
:attr:`StepRecord.turn_rates_radps` (the monitor needs it); other versions are rejected.
"""

from __future__ import annotations

import contextlib
import dataclasses
import gzip
import io
import json
import os
import tempfile
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import IO, Any

import numpy as np

from corca_env.atomic import publish
from corca_env.config import MonitorConfig, from_dict, to_dict
from corca_env.data_types import EpisodeSetup, StepRecord
from corca_env.metrics.summary import EpisodeMetrics, SummaryValue

LOG_FORMAT = "corca_env.episode_log"
LOG_VERSION = 2
_BOOL_FIELDS = ("at_goal", "active", "arrived", "touching")
_INT_FIELDS = ("new_robot_contacts", "new_wall_contacts")


@dataclass(frozen=True)
class EpisodeLog:
    """A log read back whole: its header and its step records, in order."""

    setup: EpisodeSetup
    config: MonitorConfig
    records: list[StepRecord]


def _plain(value: Any) -> Any:
    return value.tolist() if isinstance(value, np.ndarray) else value


def _setup_to_dict(setup: EpisodeSetup) -> dict[str, Any]:
    return {f.name: _plain(getattr(setup, f.name)) for f in dataclasses.fields(setup)}


def _setup_from_dict(data: dict[str, Any]) -> EpisodeSetup:
    return EpisodeSetup(
        dt_s=float(data["dt_s"]),
        radii_m=np.asarray(data["radii_m"], dtype=float),
        max_speeds_mps=np.asarray(data["max_speeds_mps"], dtype=float),
        starts_world=np.asarray(data["starts_world"], dtype=float).reshape(-1, 2),
        episodic=bool(data["episodic"]),
    )


def record_to_dict(record: StepRecord) -> dict[str, Any]:
    """Plain-data view of a step record (lists instead of arrays)."""
    return {f.name: _plain(getattr(record, f.name)) for f in dataclasses.fields(record)}


def record_from_dict(data: dict[str, Any]) -> StepRecord:
    """Rebuild a step record from :func:`record_to_dict` output."""
    fields: dict[str, Any] = {"time_s": float(data["time_s"])}
    for name in ("positions_world", "velocities_world", "goals_world"):
        fields[name] = np.asarray(data[name], dtype=float).reshape(-1, 2)
    fields["turn_rates_radps"] = np.asarray(data["turn_rates_radps"], dtype=float)
    for name in _BOOL_FIELDS:
        fields[name] = np.asarray(data[name], dtype=bool)
    for name in _INT_FIELDS:
        fields[name] = int(data[name])
    return StepRecord(**fields)


def _is_gz(path: Path) -> bool:
    return path.suffix == ".gz"


def _text_writer(raw: IO[bytes], gz: bool) -> io.TextIOWrapper:
    """UTF-8 text stream on an open binary file, gzip-compressed (reproducibly) when asked."""
    binary: gzip.GzipFile | IO[bytes] = (
        gzip.GzipFile(filename="", mode="wb", fileobj=raw, mtime=0) if gz else raw
    )
    return io.TextIOWrapper(binary, encoding="utf-8", newline="\n")


def _text_reader(path: Path) -> IO[str]:
    if _is_gz(path):
        return gzip.open(path, "rt", encoding="utf-8")
    return open(path, encoding="utf-8")


class EpisodeLogWriter:
    """Writes an episode log atomically; use as a context manager.

    Example:
        >>> with EpisodeLogWriter(path, setup, config) as log:  # doctest: +SKIP
        ...     log.write(record)
    """

    def __init__(self, path: str | Path, setup: EpisodeSetup, config: MonitorConfig) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(
            dir=self.path.parent, prefix=f".{self.path.name}.", suffix=".tmp"
        )
        self._tmp = Path(tmp)
        self._raw = os.fdopen(fd, "wb")
        self._stream = _text_writer(self._raw, _is_gz(self.path))
        header = {
            "format": LOG_FORMAT,
            "version": LOG_VERSION,
            "setup": _setup_to_dict(setup),
            "monitor": to_dict(config),
        }
        self._stream.write(json.dumps(header) + "\n")

    def write(self, record: StepRecord) -> None:
        """Append one step."""
        self._stream.write(json.dumps(record_to_dict(record)) + "\n")

    def close(self) -> None:
        """Finish the file, flush it to disk and move it into place."""
        try:
            binary = self._stream.detach()
            if binary is not self._raw:
                binary.close()  # the gzip trailer; the raw file stays open
            self._raw.flush()
            os.fsync(self._raw.fileno())
            self._raw.close()
            publish(self._tmp, self.path)
        except BaseException:
            self.abort()
            raise

    def abort(self) -> None:
        """Drop the partial file; the target is left untouched."""
        with contextlib.suppress(ValueError, OSError):  # already detached or closed
            self._stream.close()
        if not self._raw.closed:
            self._raw.close()
        self._tmp.unlink(missing_ok=True)

    def __enter__(self) -> EpisodeLogWriter:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()


def write_log(
    path: str | Path, setup: EpisodeSetup, config: MonitorConfig, records: Iterable[StepRecord]
) -> None:
    """Write a whole episode log atomically."""
    with EpisodeLogWriter(path, setup, config) as log:
        for record in records:
            log.write(record)


@contextlib.contextmanager
def _opened(path: str | Path) -> Iterator[tuple[EpisodeSetup, MonitorConfig, Iterator[StepRecord]]]:
    """Open a log: its setup, its thresholds and a lazy iterator over its records."""
    with _text_reader(Path(path)) as stream:
        first = stream.readline()
        try:
            header = json.loads(first)
        except json.JSONDecodeError as err:
            raise ValueError(f"{path}: not an episode log (first line: {first[:60]!r})") from err
        if (
            not isinstance(header, dict)
            or header.get("format") != LOG_FORMAT
            or header.get("version") != LOG_VERSION
        ):
            found = header if not isinstance(header, dict) else header.get("format")
            raise ValueError(f"{path}: not a {LOG_FORMAT} v{LOG_VERSION} file (header {found!r})")
        setup = _setup_from_dict(header["setup"])
        config = from_dict(MonitorConfig, header["monitor"], "monitor.")
        yield setup, config, (record_from_dict(json.loads(line)) for line in stream if line.strip())


def read_log(path: str | Path) -> EpisodeLog:
    """Read a whole episode log into memory."""
    with _opened(path) as (setup, config, records):
        return EpisodeLog(setup, config, list(records))


def recompute(path: str | Path, config: MonitorConfig | None = None) -> dict[str, SummaryValue]:
    """Replay a log through :class:`EpisodeMetrics` and return its summary.

    Args:
        path: Episode log (``.jsonl`` or ``.jsonl.gz``).
        config: Thresholds to apply instead of the logged ones (e.g. to study their effect).
    """
    with _opened(path) as (setup, logged, records):
        metrics = EpisodeMetrics(config or logged, setup)
        for record in records:
            metrics.update(record)
    return metrics.summary()
