"""Experiment definitions: which policies, on which scenario, for how many seeded episodes."""

from __future__ import annotations

import copy
import itertools
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from corca_env.config import ConfigError, from_dict, load_yaml, require, to_dict

SWEEPABLE = ("scenario", "episodes", "duration_s", "seed", "env", "scenario_params")
"""Experiment fields a ``sweep`` key may start with (the rest name the compared policies)."""


@dataclass(frozen=True)
class PolicySpec:
    """A policy by registered name with its parameters and the label used in reports."""

    name: str
    params: Mapping[str, Any] = field(default_factory=dict)
    label: str = ""

    @property
    def title(self) -> str:
        """The label, or the name when no label is set."""
        return self.label or self.name


@dataclass(frozen=True)
class QuickSettings:
    """The reduced protocol that ``--quick`` runs (CI, smoke checks)."""

    episodes: int = 2
    duration_s: float = 60.0


@dataclass(frozen=True)
class Experiment:
    """An evaluation protocol.

    Attributes:
        name: Experiment name (reports and run folders).
        scenario: Registered scenario name.
        policies: Policies to compare, evaluated on the same seeds.
        episodes: Episodes per policy.
        duration_s: Simulated length of each episode (``None``: the scenario's).
        seed: Episode ``k`` is reset with seed ``seed + k``, whatever the worker count.
        env: Overrides merged onto the scenario's env config.
        scenario_params: Overrides of the scenario builder's params.
        video_s: Length of the example video (0 = none).
        quick: What ``--quick`` runs instead.
        sweep: Dotted field path -> list of values, e.g. ``{"scenario_params.width_m": [1.6,
            1.8]}``: the experiment runs once per value (per combination, a grid, for several
            keys), each point resumable on its own (:meth:`points`).
    """

    name: str = "experiment"
    scenario: str = "roaming"
    policies: tuple[PolicySpec, ...] = (PolicySpec("orca"),)
    episodes: int = 10
    duration_s: float | None = None
    seed: int = 0
    env: Mapping[str, Any] = field(default_factory=dict)
    scenario_params: Mapping[str, Any] = field(default_factory=dict)
    video_s: float = 60.0
    quick: QuickSettings = field(default_factory=QuickSettings)
    sweep: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        require(self.episodes >= 1, "episodes", self.episodes, "an integer >= 1")
        require(len(self.policies) >= 1, "policies", self.policies, "at least one policy")
        titles = [p.title for p in self.policies]
        require(len(set(titles)) == len(titles), "policies", titles, "distinct labels")
        if self.duration_s is not None:
            require(self.duration_s > 0, "duration_s", self.duration_s, "a value > 0")
        require(self.video_s >= 0, "video_s", self.video_s, "a value >= 0")
        for key, values in self.sweep.items():
            head = str(key).split(".")[0]
            require(head in SWEEPABLE, f"sweep.{key}", head, f"a path into {', '.join(SWEEPABLE)}")
            ok = isinstance(values, list | tuple) and len(values) > 0
            require(ok, f"sweep.{key}", values, "a non-empty list of values")

    def points(self) -> list[tuple[dict[str, Any], Experiment]]:
        """One ``({path: value}, experiment)`` per sweep point, the grid in row-major order.

        Each point is this experiment with the values set at their dotted paths and no sweep,
        validated strictly as a whole experiment (a bad path or value fails before any run).
        """
        keys = list(self.sweep)
        base = to_dict(replace(self, sweep={}))
        out = []
        for values in itertools.product(*(self.sweep[k] for k in keys)):
            data = copy.deepcopy(base)
            for key, value in zip(keys, values, strict=True):
                *parents, leaf = key.split(".")
                node = data
                for part in parents:
                    child = node.get(part)
                    node[part] = child = dict(child) if isinstance(child, Mapping) else {}
                    node = child
                node[leaf] = value
            point = dict(zip(keys, values, strict=True))
            try:
                out.append((point, from_dict(Experiment, data)))
            except ConfigError as err:
                raise ConfigError(f"sweep point {point}: {err}") from None
        return out

    def quick_version(self) -> Experiment:
        """The same experiment reduced to its ``quick`` settings."""
        return replace(self, episodes=self.quick.episodes, duration_s=self.quick.duration_s)

    @classmethod
    def from_yaml(cls, path: str | Path) -> Experiment:
        """Load an experiment file strictly (unknown keys are errors with a hint)."""
        return from_dict(cls, load_yaml(path))
