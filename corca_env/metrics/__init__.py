"""Metrics computed alike for every policy: deadlock monitor, episode summary, episode logs."""

from corca_env.metrics.log import (
    EpisodeLog,
    EpisodeLogWriter,
    read_log,
    recompute,
    record_from_dict,
    record_to_dict,
    write_log,
)
from corca_env.metrics.monitor import DeadlockMonitor, MonitorFlags
from corca_env.metrics.summary import EpisodeMetrics, SummaryValue

__all__ = [
    "DeadlockMonitor",
    "EpisodeLog",
    "EpisodeLogWriter",
    "EpisodeMetrics",
    "MonitorFlags",
    "SummaryValue",
    "read_log",
    "recompute",
    "record_from_dict",
    "record_to_dict",
    "write_log",
]
