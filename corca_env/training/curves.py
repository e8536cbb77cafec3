"""The learning curve of a run, read back from its TensorBoard event files, as a PNG."""

from __future__ import annotations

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


def plot_learning_curve(tb_dir: Path, out_png: Path, title: str) -> bool:
    """Write the panels of :data:`CURVES` to ``out_png``; False when there is nothing to plot."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scalars = read_scalars(tb_dir)
    panels = [(tag, label) for tag, label in CURVES if scalars.get(tag)]
    if not panels:
        return False
    fig, axes = plt.subplots(len(panels), 1, figsize=(7, 2.2 * len(panels)), sharex=True)
    for ax, (tag, label) in zip(getattr(axes, "flat", [axes]), panels, strict=True):
        steps, values = zip(*scalars[tag], strict=True)
        ax.plot(steps, values, marker="." if tag.startswith("eval/") else None)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
    fig.axes[-1].set_xlabel("agent-steps")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out_png, dpi=90)
    plt.close(fig)
    return True
