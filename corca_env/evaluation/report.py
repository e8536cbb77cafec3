"""Aggregating episode summaries per policy, and the paper's Table 1 beside ours."""

from __future__ import annotations

import csv
import functools
import io
import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

PAPER_TABLE1: tuple[tuple[str, str, str, float, float], ...] = (
    ("Max velocity (m/s)", "max_speed_mps", "max", 0.7, 0.7),
    ("Min velocity other than halt (m/s)", "min_moving_speed_mps", "min", 0.2, 0.2),
    ("Average velocity (m/s)", "mean_speed_mps", "mean", 0.5, 0.45),
    ("Single robot halts (not a deadlock)", "halts_single", "sum", 7936, 8092),
    ("Several robots halt at different locations", "halts_multiple_separate", "sum", 774, 786),
    (
        "Several robots halt at one location (deadlock or collision)",
        "halts_multiple_overlapping",
        "sum",
        252,
        0,
    ),
)
"""Rows of the paper's Table 1: label, summary key, how episodes combine, ORCA, C-ORCA."""

PAPER_PROTOCOL = (120, 3600.0)
"""The paper's Table 1: 120 simulations of 3600 s per policy (roaming); totals compare only so."""

PAPER_COLUMN = {"orca": 0, "corca": 1, "c-orca": 1}
"""Which paper value a policy label is compared with."""

EXTRA_ROWS: tuple[tuple[str, str, str], ...] = (
    ("Deadlocks", "deadlocks", "sum"),
    ("Collisions (overlapping halts in contact)", "collisions", "sum"),
    ("Robot-robot contacts", "robot_contacts", "sum"),
    ("Robot-wall contacts", "wall_contacts", "sum"),
    ("Success rate", "success_rate", "mean"),
    ("Goals reached per hour", "goals_per_hour", "mean"),
    ("Time in deadlock (robot-s)", "deadlock_time_s", "sum"),
    ("Stalls (no progress for t_deadlock_s, halted or not)", "stalls", "sum"),
    ("Group stalls (two or more stalled robots at one location)", "group_stalls", "sum"),
    ("Minimum separation (m)", "min_separation_m", "min"),
)
"""Further rows reported beyond the paper's."""

SUMMARY_KEYS = (
    "max_speed_mps", "min_moving_speed_mps", "mean_speed_mps", "halts_single",
    "halts_multiple_separate", "halts_multiple_overlapping", "deadlocks", "collisions",
    "success_rate", "time_to_goal_s", "goals_reached", "goals_per_hour", "path_length_ratio",
    "robot_contacts", "wall_contacts", "contacts_per_hour", "min_separation_m",
    "halt_time_s", "deadlock_time_s", "stuck_time_s", "stalls", "stall_time_s", "group_stalls",
    "group_stall_time_s",
)  # fmt: skip
"""Scalar per-episode keys that every aggregate reports."""

OPTIONAL_PREFIXES = ("estimator_",)
"""Scalar keys that only some configurations report (the estimate's quality under ``sonar``
perception), aggregated as means wherever an episode has them."""


def _t_cdf_upper_half(t: float, dof: int, intervals: int = 400) -> float:
    """Integral of Student's t density from 0 to ``t`` (Simpson's rule on a smooth integrand)."""
    log_norm = math.lgamma((dof + 1) / 2) - math.lgamma(dof / 2) - 0.5 * math.log(dof * math.pi)
    h = t / intervals
    total = 0.0
    for k in range(intervals + 1):
        x = k * h
        weight = 1 if k in (0, intervals) else (4 if k % 2 else 2)
        total += weight * math.exp(log_norm - (dof + 1) / 2 * math.log1p(x * x / dof))
    return total * h / 3


@functools.lru_cache(maxsize=256)
def t_quantile_975(dof: int) -> float:
    """Two-sided 95 % Student-t quantile, by bisection on the numerically integrated density."""
    if dof <= 0:
        return math.nan
    if dof == 1:
        return math.tan(math.pi * 0.475)  # the Cauchy case, in closed form
    low, high = 0.0, 20.0
    for _ in range(40):
        mid = (low + high) / 2
        if _t_cdf_upper_half(mid, dof) < 0.475:
            low = mid
        else:
            high = mid
    return (low + high) / 2


def mean_ci95(values: Sequence[float | None]) -> tuple[float, float]:
    """Mean over episodes and the half-width of its 95 % confidence interval.

    ``None`` and NaN (undefined values) are dropped; equal values give exactly 0, not the
    rounding noise of their floating-point mean (``0.7 ± 4e-17``).
    """
    data = np.asarray([v for v in values if v is not None and not math.isnan(v)], dtype=float)
    if len(data) == 0:
        return math.nan, math.nan
    if len(data) == 1:
        return float(data[0]), math.nan
    if np.all(data == data[0]):
        return float(data[0]), 0.0
    half = t_quantile_975(len(data) - 1) * float(np.std(data, ddof=1)) / math.sqrt(len(data))
    return float(np.mean(data)), half


def _combine(values: Sequence[float | None], how: str) -> float:
    finite = [v for v in values if v is not None and not math.isnan(v)]
    if not finite:
        return math.nan
    combine: dict[str, Callable[[list[float]], Any]] = {
        "sum": np.sum,
        "max": np.max,
        "min": np.min,
        "mean": np.mean,
    }
    return float(combine[how](finite))


def _number(value: Any) -> float:
    return math.nan if value is None else float(value)


def identical_episodes(episodes: Sequence[dict[str, Any]]) -> bool:
    """Whether two or more episodes have one and the same summary (a scenario without any draw).

    An exactly symmetric scenario with exact perception gives the same episode for every seed;
    its "confidence interval" would only be rounding noise.
    """
    if len(episodes) < 2:
        return False
    first = [_number(episodes[0][key]) for key in SUMMARY_KEYS]
    for episode in episodes[1:]:
        for a, key in zip(first, SUMMARY_KEYS, strict=True):
            b = _number(episode[key])
            if not (a == b or (math.isnan(a) and math.isnan(b))):
                return False
    return True


def aggregate(episodes: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Totals (the paper's convention) and per-episode mean +- 95 % CI of one policy's episodes.

    Undefined values (``None`` or NaN, e.g. the time to goal of a robot that never arrived) are
    left out of the means and totals; a key with no value at all aggregates to NaN.
    """
    how = {key: h for _, key, h, *_ in PAPER_TABLE1} | {key: h for _, key, h in EXTRA_ROWS}
    out: dict[str, Any] = {
        "simulations": len(episodes),
        "time_per_simulation_s": float(np.mean([e["duration_s"] for e in episodes])),
        "total_time_s": float(np.sum([e["duration_s"] for e in episodes])),
        "wall_time_s": float(np.sum([e["wall_time_s"] for e in episodes])),
        "identical_episodes": identical_episodes(episodes),
    }
    optional = sorted({k for e in episodes for k in e if k.startswith(OPTIONAL_PREFIXES)})
    for key in (*SUMMARY_KEYS, *optional):
        values = [_number(e.get(key)) for e in episodes]
        mean, half = mean_ci95(values)
        out[key] = _combine(values, how.get(key, "mean"))
        out[f"{key}_episode_mean"] = mean
        out[f"{key}_episode_ci95"] = half
    out["contacts_per_hour"] = (
        3600.0 * (out["robot_contacts"] + out["wall_contacts"]) / max(out["total_time_s"], 1e-9)
    )
    out["speed_histogram"] = np.sum([e["speed_histogram"] for e in episodes], axis=0).tolist()
    return out


def _fmt(value: float) -> str:
    if value is None or math.isnan(value):
        return "n/a"
    if float(value).is_integer() and abs(value) >= 1:
        return f"{int(value)}"
    return f"{value:.3g}"


def paper_comparable(agg: dict[str, Any]) -> bool:
    """Whether a policy's aggregate ran the paper's length: 120 simulations of 3600 s."""
    episodes, seconds = PAPER_PROTOCOL
    length = agg["time_per_simulation_s"]
    return bool(agg["simulations"] == episodes and abs(length - seconds) < 1.0)


def table_markdown(summary: dict[str, dict[str, Any]], title: str, paper: bool = False) -> str:
    """Table 1 in Markdown: per policy our total, our per-episode mean +- 95 % CI, the paper's.

    Args:
        summary: Per-policy aggregates (:func:`aggregate`).
        title: The table's heading.
        paper: Whether this is the paper's protocol (roaming, as in Table 1): only then do the
            paper's values get "(paper)" columns, marked not comparable when the run is shorter
            than the paper's 120 x 3600 s (``--quick``).
    """
    policies = list(summary)
    beside = {p: paper and p.lower() in PAPER_COLUMN for p in policies}
    comparable = all(paper_comparable(summary[p]) for p in policies)
    paper_title = "paper" if comparable else "paper, not comparable"
    header = ["Metric"]
    for policy in policies:
        header += [f"{policy} (ours, total)", f"{policy} (ours, per episode)"]
        if beside[policy]:
            header.append(f"{policy} ({paper_title})")
    lines = [f"# {title}", "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    rows: list[tuple[str, str, tuple[float, float] | None]] = [
        (label, key, (orca, corca)) for label, key, _, orca, corca in PAPER_TABLE1
    ]
    rows += [(label, key, None) for label, key, _ in EXTRA_ROWS]
    for label, key, paper_values in rows:
        cells = [label]
        for policy in policies:
            agg = summary[policy]
            mean, half = agg[f"{key}_episode_mean"], agg[f"{key}_episode_ci95"]
            one_case = agg.get("identical_episodes", False)
            if abs(half) <= 1e-9 * max(abs(mean), 1.0):
                half = 0.0  # rounding noise of a mean over equal values, not a spread
            ci = _fmt(mean) if one_case or math.isnan(half) else f"{_fmt(mean)} ± {_fmt(half)}"
            cells += [_fmt(agg[key]), ci]
            if beside[policy]:
                column = PAPER_COLUMN[policy.lower()]
                cells.append(_fmt(paper_values[column]) if paper_values else "—")
        lines.append("| " + " | ".join(cells) + " |")
    sims = ", ".join(
        f"{p}: {summary[p]['simulations']} x {summary[p]['time_per_simulation_s']:.0f} s"
        for p in policies
    )
    lines += [
        "",
        f"Simulations: {sims}. Totals are summed over episodes as in the paper; "
        "per-episode values are mean ± 95 % CI (Student t).",
    ]
    if any(beside.values()) and not comparable:
        lines += ["", f"{NOT_COMPARABLE}."]
    if symmetric_notice(summary):
        lines += ["", symmetric_notice(summary)]
    return "\n".join(lines) + "\n"


NOT_COMPARABLE = (
    "The paper's values are totals over 120 simulations of 3600 s per policy; this run is "
    "shorter (--quick or fewer episodes), so they are not comparable with ours"
)


def symmetric_notice(summary: dict[str, dict[str, Any]]) -> str:
    """The notice for policies whose episodes were all one case (empty when none were)."""
    same = [p for p, agg in summary.items() if agg.get("identical_episodes", False)]
    if not same:
        return ""
    counts = sorted({summary[p]["simulations"] for p in same})
    return (
        f"{', '.join(same)}: all {' or '.join(map(str, counts))} episodes are one and the same "
        "case (the scenario draws nothing at random, so every seed gives the same episode): the "
        "per-episode values have no confidence interval; use a jittered scenario (e.g. "
        "antipodal_jittered) or noisy perception for a spread."
    )


def summary_csv(summary: dict[str, dict[str, Any]]) -> str:
    """One CSV row per policy with every scalar aggregate."""
    keys = [k for k, v in next(iter(summary.values())).items() if not isinstance(v, list)]
    buffer = io.StringIO()
    writer = csv.writer(buffer)
    writer.writerow(["policy", *keys])
    for policy, agg in summary.items():
        writer.writerow([policy, *(agg[k] for k in keys)])
    return buffer.getvalue()
