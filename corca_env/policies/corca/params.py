"""C-ORCA settings: the rule switches, their thresholds and the ORCA core, loaded strictly."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from corca_env.config import from_dict, load_yaml, require
from corca_env.policies.orca.params import OrcaParams


@dataclass(frozen=True)
class RuleSwitches:
    """Which traffic rules are on (each can be switched off alone for ablations).

    Attributes:
        right_priority: Yield (take the larger share) to a conflicting robot on the right.
        keep_left: In a corridor wide enough for two lanes, keep to the lane on the left of
            travel while a robot comes head-on; in any corridor, follow a robot ahead that
            cannot be passed (:mod:`.rules.keep_left`).
        overtaking: Pass a slower robot ahead by a lane change to the right (to the left where
            only the left has room); the overtaken keeps left, does not speed up and takes the
            larger share.
        left_turn: Rotate the preferred velocity left while, kept, it would collide within the
            time horizon with a robot not travelling the same way (head-on, crossing, standing).
        deadlock_recovery: A robot blocked for a while yields by the compass convention.
        squeeze: A robot that ORCA stops short of a gap plans, for a while, at a lower speed
            with the smaller margins that speed needs, if that lets it move: on ``diff`` the
            tracking margin (NH-ORCA's, the speed limit times the control step), on ``omni``
            the safety margin and robot clearance in proportion to the speed
            (:func:`~corca_env.policies.corca.rules.squeeze.squeeze_margins`).
        turn_guard: On ``diff``, refuse a turn that would sweep the own footprint into a
            neighbour's bounding disc and move along the own axis instead
            (:mod:`.rules.close_quarters`).
        brake_guard: On ``diff``, drive along the heading no faster than lets the robot stop,
            at its acceleration bound, before its footprint reaches a neighbour's disc
            (:mod:`.rules.close_quarters`).
        passage_priority: A robot coming out of a narrow passage (a doorway) goes first; one
            that is not near it takes the whole avoidance for it and waits while its way leads
            at it (:mod:`.rules.passage`).
        echo_brake_guard: On ``diff``, the brake guard also stops short of the points the own
            sonar echoes from where neither a known wall nor a perceived neighbour's disc
            explains them: a range is measured, an estimated neighbour may be 0.2 m off
            (:mod:`.rules.close_quarters`). On exact perception (single ray) it changes nothing.
    """

    right_priority: bool = True
    keep_left: bool = True
    overtaking: bool = True
    left_turn: bool = True
    deadlock_recovery: bool = True
    squeeze: bool = True
    turn_guard: bool = True
    brake_guard: bool = True
    passage_priority: bool = True
    echo_brake_guard: bool = True


@dataclass(frozen=True)
class RuleThresholds:
    """The numbers that make the rules precise (definitions in :mod:`.rules`).

    Attributes:
        yield_share: Share of the avoidance taken for a conflicting robot one must give way to
            (right-hand robot, overtaker); 0.5 is ORCA's reciprocal share, 1.0 all of it.
        right_min_deg: A robot is "on the right" when its bearing (from the own direction of
            travel, CCW positive) lies in ``[-right_max_deg, -right_min_deg]``.
        right_max_deg: See ``right_min_deg``.
        same_direction_deg: Another robot moves "the same way" when its velocity is within this
            angle of the own direction of travel.
        head_on_deg: It comes "head-on" when its velocity is within this angle of the opposite.
        moving_mps: Slower than this, a robot is "standing" (its direction is undefined).
        slower_mps: A robot ahead is "slower" when its speed along the own direction is this much
            below the own preferred speed.
        behind_deg: "Behind" is a bearing within this angle of straight behind.
        overtake_range_m: Overtaking is considered for robots closer than this (centres).
        overtake_clearance_m: The overtaker keeps changing lane until the slower robot's lateral
            offset exceeds the combined ORCA radius plus this.
        overtake_angle_deg: The overtaker heads at least this far off its direction of travel, to
            the passing side; steeper (up to 90 deg) where this would not clear the target by
            the combined radius plus ``overtake_clearance_m``
            (:func:`.rules.overtaking.lane_change_angle`).
        lane_offset_m: The overtaken robot's lane, metres left of the line from where the goal
            was taken to it.
        lane_lookahead_m: The lane is pursued towards a point this far ahead along it.
        lane_range_m: The keep-left lane is used only while a robot coming head-on is closer
            than this; 0 (the default): in every corridor, whether or not one is coming, so
            that groups are in file before they meet.
        lane_width_max_m: Free width across the direction of travel (to the known walls) below
            which the robot is in a corridor and keeps left; wider is open space, no lane.
        lane_ahead_m: A lane also needs the corridor to go on this far ahead (the free width
            there below ``lane_width_max_m`` too): at a junction or the mouth of a corridor
            there is no lane (0: no such check).
        passage_range_m: Passage priority counts only robots coming out of a passage within
            this distance.
        left_turn_deg: Leftward rotation of the preferred velocity while it is in conflict.
        block_speed_mps: Own speed and ORCA's new speed below this, with somewhere to go, is
            "blocked".
        block_range_m: ... when a robot ahead is closer than the combined radius plus this.
        block_time_s: Blocked this long, the robot applies the compass convention once.
        yield_time_s: A yielding robot backs away for this long.
        yield_speed_mps: Speed of the back-away manoeuvre.
        compass_deadband_m: The compass convention compares x, or y when ``|dx|`` is below this.
        stuck_time_s: A robot with a robot ahead that has come no more than ``stuck_progress_m``
            closer to its goal for this long is blocked too, however it jitters (0: off).
        stuck_progress_m: Progress towards the goal that restarts the stuck clock.
        squeeze_speed_mps: Speed limit while squeezing.
        squeeze_time_s: A squeeze, once begun, lasts this long (a robot inside the full-speed
            disc would otherwise be pushed straight back out of the gap).
        robot_clearance_m: Extra clearance kept from other robots (added to their perceived
            radius in every rule and in ORCA); walls keep ORCA's own margin, so that narrow
            doorways stay passable.
        echo_margin_m: The echo brake guard stops this far short of an echo that neither a
            known wall nor a perceived neighbour explains (most likely another robot's
            surface, which that robot's own turn can move out by up to the footprint's
            half-diagonal less its half-width, 0.15 m).
        echo_range_m: The echo brake guard reads only echoes this near (2 m: four times the
            0.5 m a robot needs to stop from 0.7 m/s).
        echo_wall_tol_m: An echo point this close to a known wall is that wall's.
        echo_disc_tol_m: An echo point this close to a perceived neighbour's disc is that
            neighbour's: on exact perception every echo off a robot lies within its disc, and
            0.1 m is five standard deviations of the perception noise of the studies (0.02 m),
            so noisy exact perception is explained too; a sonar estimate misplaced by more is
            what the guard is for.
    """

    yield_share: float = 0.8
    right_min_deg: float = 15.0
    right_max_deg: float = 150.0
    same_direction_deg: float = 45.0
    head_on_deg: float = 30.0
    moving_mps: float = 0.05
    slower_mps: float = 0.1
    behind_deg: float = 30.0
    overtake_range_m: float = 3.0
    overtake_clearance_m: float = 0.2
    overtake_angle_deg: float = 30.0
    lane_offset_m: float = 0.3
    lane_lookahead_m: float = 1.5
    lane_range_m: float = 0.0
    passage_range_m: float = 3.0
    lane_width_max_m: float = 4.0
    lane_ahead_m: float = 3.0
    left_turn_deg: float = 30.0
    block_speed_mps: float = 0.05
    block_range_m: float = 0.5
    block_time_s: float = 2.0
    yield_time_s: float = 3.0
    yield_speed_mps: float = 0.35
    compass_deadband_m: float = 0.1
    stuck_time_s: float = 8.0
    stuck_progress_m: float = 0.25
    squeeze_speed_mps: float = 0.2
    squeeze_time_s: float = 3.0
    robot_clearance_m: float = 0.05
    echo_margin_m: float = 0.2
    echo_range_m: float = 2.0
    echo_wall_tol_m: float = 0.1
    echo_disc_tol_m: float = 0.1

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            require(value >= 0, f.name, value, "a value >= 0")
        share = self.yield_share
        require(0.5 <= share <= 1.0, "yield_share", share, "0.5 <= share <= 1 (never below 0.5)")
        right = self.right_min_deg
        allowed = f"0 <= right_min_deg < right_max_deg = {self.right_max_deg} <= 180"
        require(right < self.right_max_deg <= 180, "right_min_deg", right, allowed)


@dataclass(frozen=True)
class CorcaParams:
    """Everything a :class:`~corca_env.policies.corca.policy.CorcaPolicy` needs.

    Attributes:
        orca: The ORCA core (horizons, neighbours, margins); docs/decisions.md
            is why its time horizon stays 2 s.
        rules: Rule switches.
        thresholds: Rule thresholds.
    """

    orca: OrcaParams = field(default_factory=OrcaParams)
    rules: RuleSwitches = field(default_factory=RuleSwitches)
    thresholds: RuleThresholds = field(default_factory=RuleThresholds)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> CorcaParams:
        """Build from a mapping, strictly (errors name the dotted field)."""
        return from_dict(cls, data, "corca.")

    @classmethod
    def from_yaml(cls, path: str | Path) -> CorcaParams:
        """Load from a YAML file such as ``configs/policies/corca.yaml``."""
        return cls.from_dict(load_yaml(path))
