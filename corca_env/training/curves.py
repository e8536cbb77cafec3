"""The learning curve of a run, or of a curriculum's runs in order, from TensorBoard, as a PNG.

``python -m corca_env.training.curves --out curve.png RUN_TB [RUN_TB ...]`` plots consecutive
stages (each warm-started from the one before, ``init_from``) on one agent-step axis.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

CURVES = (
    ("rollout/ep_rew_mean", "episode return per robot (training)"),
    ("rollout/success_rate", "success rate (training episodes)"),
    ("eval/success_rate", "success rate (evaluation)"),
    ("eval/contacts_per_hour", "contacts per hour (evaluation)"),
    ("eval/deadlocks_per_hour", "deadlocks per hour (evaluation)"),
)
"""TensorBoard tags plotted, one panel each (tags a run lacks are skipped)."""


def read_scalars(tb_dir: Path) -> dict[str, list[tuple[int, float]]]:
    """Every scalar tag of the event files under ``tb_dir``: ``tag -> [(step, value)]``."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    scalars: dict[str, list[tuple[int, float]]] = {}
    for events in sorted(tb_dir.rglob("events.out.tfevents.*")):
        accumulator = EventAccumulator(str(events), size_guidance={"scalars": 0})
        accumulator.Reload()
        for tag in accumulator.Tags()["scalars"]:
            scalars.setdefault(tag, []).extend((e.step, e.value) for e in accumulator.Scalars(tag))
    return {tag: sorted(points) for tag, points in scalars.items()}


def read_stages(tb_dirs: Sequence[Path]) -> tuple[dict[str, list[tuple[int, float]]], list[int]]:
    """The scalars of consecutive runs on one step axis, and the step at which each run starts.

    Every run's steps are shifted by the last step logged before it (a warm-started run counts
    from 0 again).
    """
    merged: dict[str, list[tuple[int, float]]] = {}
    starts: list[int] = []
    offset = 0
    for tb_dir in tb_dirs:
        starts.append(offset)
        scalars = read_scalars(Path(tb_dir))
        for tag, points in scalars.items():
            merged.setdefault(tag, []).extend((offset + step, value) for step, value in points)
        offset += max((points[-1][0] for points in scalars.values() if points), default=0)
    return merged, starts


def plot_learning_curve(tb_dirs: Path | Sequence[Path], out_png: Path, title: str) -> bool:
    """Write the panels of :data:`CURVES` to ``out_png``; False when there is nothing to plot.

    With several runs (curriculum stages, in order) a dashed line marks where each one starts.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scalars, starts = read_stages([tb_dirs] if isinstance(tb_dirs, Path) else tb_dirs)
    panels = [(tag, label) for tag, label in CURVES if scalars.get(tag)]
    if not panels:
        return False
    fig, axes = plt.subplots(len(panels), 1, figsize=(7, 2.2 * len(panels)), sharex=True)
    for ax, (tag, label) in zip(getattr(axes, "flat", [axes]), panels, strict=True):
        steps, values = zip(*scalars[tag], strict=True)
        ax.plot(steps, values, marker="." if tag.startswith("eval/") else None)
        for start in starts[1:]:
            ax.axvline(start, color="grey", linestyle="--", linewidth=0.8)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
    fig.axes[-1].set_xlabel("agent-steps")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out_png, dpi=90)
    plt.close(fig)
    return True


def main(argv: Sequence[str] | None = None) -> int:
    """Plot one run or a curriculum's runs (TensorBoard folders, in order) to ``--out``."""
    prog = "python -m corca_env.training.curves"
    parser = argparse.ArgumentParser(prog=prog, description=__doc__)
    parser.add_argument("tb_dirs", nargs="+", type=Path, help="TensorBoard folders, in order")
    parser.add_argument("--out", type=Path, required=True, help="PNG to write")
    parser.add_argument("--title", default="PPO learning curve")
    args = parser.parse_args(argv)
    for tb_dir in args.tb_dirs:
        if not tb_dir.is_dir():
            parser.error(f"{tb_dir}: no such TensorBoard folder")
    if not plot_learning_curve(args.tb_dirs, args.out, args.title):
        parser.error(f"no scalars of {[tag for tag, _ in CURVES]} under {args.tb_dirs}")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
