"""Report figures (matplotlib, the ``render`` extra): speed histogram, halt counts, trajectories."""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _png(fig: Any) -> bytes:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110, bbox_inches="tight")
    _pyplot().close(fig)
    return buffer.getvalue()


def speed_histogram_png(summary: Mapping[str, Mapping[str, Any]], bin_mps: float) -> bytes:
    """Share of robot-time spent at each speed, one line per policy."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for policy, agg in summary.items():
        counts = np.asarray(agg["speed_histogram"], dtype=float)
        centres = (np.arange(len(counts)) + 0.5) * bin_mps
        ax.step(centres, counts / max(counts.sum(), 1.0), where="mid", label=policy)
    ax.set(xlabel="speed (m/s)", ylabel="share of robot-time", title="Speed distribution")
    ax.legend()
    return _png(fig)


HALT_KEYS = (
    "halts_single",
    "halts_multiple_separate",
    "halts_multiple_overlapping",
    "deadlocks",
    "collisions",
)
"""The counts of the halts figure, in its order."""


def _count(value: Any) -> float:
    """A count for plotting: undefined (``None`` or NaN) counts as 0."""
    return 0.0 if value is None or value != value else float(value)


def halt_counts_figure(summary: Mapping[str, Mapping[str, Any]]) -> Any:
    """Halt, deadlock and collision totals per policy, or a "no halts" panel when all are 0."""
    plt = _pyplot()
    labels = ("single", "several apart", "several at one place", "deadlocks", "collisions")
    fig, ax = plt.subplots(figsize=(7, 3.5))
    counts = {
        policy: [_count(agg.get(key)) for key in HALT_KEYS] for policy, agg in summary.items()
    }
    if not any(any(values) for values in counts.values()):
        ax.text(
            0.5,
            0.5,
            f"no halts, deadlocks or collisions\n({', '.join(summary)}, all episodes)",
            ha="center",
            va="center",
            fontsize=13,
            transform=ax.transAxes,
        )
        ax.set_axis_off()
        ax.set_title("Halts and deadlocks")
        return fig
    width = 0.8 / max(len(summary), 1)
    for k, (policy, values) in enumerate(counts.items()):
        ax.bar(np.arange(len(HALT_KEYS)) + k * width, values, width, label=policy)
    ax.set_xticks(np.arange(len(HALT_KEYS)) + width * (len(summary) - 1) / 2, labels, rotation=15)
    ax.set(ylabel="count (all episodes)", title="Halts and deadlocks", yscale="symlog")
    ax.legend()
    return fig


def halt_counts_png(summary: Mapping[str, Mapping[str, Any]]) -> bytes:
    """The halts figure (:func:`halt_counts_figure`) as PNG bytes."""
    return _png(halt_counts_figure(summary))


def trajectories_png(
    trajectory: Sequence[Sequence[Sequence[float]]], walls: np.ndarray, title: str
) -> bytes:
    """Paths of every robot in one episode, over the scene's walls."""
    plt = _pyplot()
    path = np.asarray(trajectory, dtype=float)  # (T, N, 2)
    fig, ax = plt.subplots(figsize=(5, 5))
    for a, b in walls:
        ax.plot([a[0], b[0]], [a[1], b[1]], color="black", lw=2)
    for i in range(path.shape[1]):
        ax.plot(path[:, i, 0], path[:, i, 1], lw=1)
        ax.plot(*path[0, i], "o", ms=4, color="grey")
    ax.set(aspect="equal", title=title, xlabel="x (m)", ylabel="y (m)")
    return _png(fig)


def sweep_png(rows: Sequence[Mapping[str, Any]], keys: Sequence[str], metric: str) -> bytes:
    """``metric`` against the first swept value: one line per policy and per other-key values."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 3.5))
    lines: dict[str, list[tuple[Any, float]]] = {}
    for row in rows:
        others = ", ".join(f"{k}={row[k]}" for k in keys[1:])
        label = f"{row['policy']} {others}".strip()
        value = row[metric]
        lines.setdefault(label, []).append((row[keys[0]], np.nan if value is None else value))
    for label, points in lines.items():
        xs, ys = zip(*points, strict=True)
        ax.plot(xs, ys, marker="o", label=label)
    ax.set(xlabel=keys[0], ylabel=metric, title=f"{metric} against {keys[0]}")
    ax.legend()
    return _png(fig)
