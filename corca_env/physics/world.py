"""The pymunk world: static walls, one box body per robot, fixed-step physics and contact events.

Index-based and framework-free: robot ``i`` is row ``i`` of every array. A fresh ``pymunk.Space``
is built per episode; state is read and written for all robots at once through
:class:`~corca_env.physics.body_io.BodyIO`.

A world pickles (and deep-copies) as its construction arguments plus the commands it has been
given, and unpickles by building itself again and replaying them. pymunk can pickle a space, but
a copy taken while robots touch does not step like the original (3 of 24 env runs drifted apart;
every copy taken in contact drifts from its first step): Chipmunk's contact bookkeeping is not
all restored. A replay is the same computation as the original's, so it matches bit for bit.
"""

from __future__ import annotations

import numpy as np
import pymunk

from corca_env.config import RobotConfig, SimConfig
from corca_env.data_types import ContactEvent, read_only
from corca_env.physics.body_io import BodyIO
from corca_env.physics.robot import (
    DriveLimits,
    actions_to_setpoints,
    footprint_corners,
    split_states,
    track_setpoints,
)

HISTORY_BLOCK_STEPS = 1024
"""Actions kept for replaying copies are stacked into one array per this many steps."""

ROBOT_TYPE = 1
WALL_TYPE = 2
_NO_COLLISION = pymunk.ShapeFilter(categories=0, mask=0)


class World:
    """Robots and walls in a pymunk space, advanced with a fixed control step.

    Args:
        walls: Wall segments, ``(W, 2, 2)``.
        starts: Start poses ``(N, 3)`` rows ``(x, y, heading)``.
        max_speeds_mps: Per-robot speed caps ``(N,)`` (at most ``robot.max_speed_mps``).
        robot: Body and drive of every robot.
        sim: Control step and substeps.
    """

    def __init__(
        self,
        walls: np.ndarray,
        starts: np.ndarray,
        max_speeds_mps: np.ndarray,
        robot: RobotConfig,
        sim: SimConfig,
    ) -> None:
        self._init_args = (
            np.array(walls, dtype=float), np.array(starts, dtype=float),
            np.array(max_speeds_mps, dtype=float), robot, sim,
        )  # fmt: skip
        self._history: list[np.ndarray | int] = []
        """The commands so far, in order: ``(k, N, 2)`` blocks of :meth:`step` actions and
        :meth:`disable`'s robots (ints). The open block grows in :attr:`_recent`."""
        self._recent: list[np.ndarray] = []
        self.robot = robot
        self.sim = sim
        self.num_robots = len(starts)
        self.limits = DriveLimits.from_config(robot, max_speeds_mps)
        self._substeps_done = 0
        self.events: list[ContactEvent] = []
        self._touching_pairs: set[tuple[int, int]] = set()
        self._touching: np.ndarray | None = None  # the mask of the pairs, until they change
        self._space = pymunk.Space()
        self._space.damping = 1.0
        self._space.collision_slop = 1e-3  # metres; pymunk's default (0.1) is meant for pixels
        self._add_walls(walls)
        self._bodies = self._add_robots(starts)
        self._index = {shape: i for i, body in enumerate(self._bodies) for shape in body.shapes}
        self._space.on_collision(ROBOT_TYPE, ROBOT_TYPE, begin=self._begin, separate=self._separate)
        self._space.on_collision(ROBOT_TYPE, WALL_TYPE, begin=self._begin)
        self._accel_limits = np.stack(
            (self.limits.max_accel_mps2, self.limits.max_turn_accel_radps2), axis=1
        )
        self._make_buffers()

    def _make_buffers(self) -> None:
        """Create the batch I/O (C data: rebuilt after unpickling, never pickled)."""
        self._io = BodyIO(self._space)
        self._states = self._io.states[: self.num_robots]

    def __getstate__(self) -> dict[str, object]:
        self._history += self._flushed()  # same commands, one block more: replays alike
        return {"init": self._init_args, "history": list(self._history)}

    def __setstate__(self, state: dict[str, object]) -> None:
        init, history = state["init"], state["history"]
        self.__init__(*init)  # type: ignore[misc]
        for op in history:  # type: ignore[attr-defined]
            if isinstance(op, np.ndarray):
                for actions in op:
                    self.step(actions)
            else:
                self.disable(op)

    def _flushed(self) -> list[np.ndarray]:
        """The open block of actions as one ``(k, N, 2)`` array (none if empty); starts anew."""
        block, self._recent = self._recent, []
        return [np.stack(block)] if block else []

    def _add_walls(self, walls: np.ndarray) -> None:
        for a, b in walls:
            shape = pymunk.Segment(self._space.static_body, tuple(a), tuple(b), 0.0)
            shape.collision_type = WALL_TYPE
            shape.friction = 0.5
            self._space.add(shape)

    def _add_robots(self, starts: np.ndarray) -> list[pymunk.Body]:
        corners = [tuple(c) for c in footprint_corners(self.robot)]
        moment = pymunk.moment_for_poly(self.robot.mass_kg, corners)
        bodies = []
        for x, y, heading in starts:
            body = pymunk.Body(self.robot.mass_kg, moment)
            body.position = (float(x), float(y))
            body.angle = float(heading)
            shape = pymunk.Poly(body, corners)
            shape.collision_type = ROBOT_TYPE
            shape.friction = 0.5
            self._space.add(body, shape)
            bodies.append(body)
        return bodies

    @property
    def time_s(self) -> float:
        """Simulated time, counted in whole substeps so that it never drifts."""
        return self._substeps_done * self.sim.dt_s / self.sim.substeps

    def _begin(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        shape_a, shape_b = arbiter.shapes
        points = arbiter.contact_point_set.points
        robot = self._index[shape_a]
        other = self._index.get(shape_b, -1)
        point = points[0].point_a if points else self._bodies[robot].position
        if other >= 0:
            self._touching_pairs.add((min(robot, other), max(robot, other)))
            self._touching = None
        self.events.append(ContactEvent(self.time_s, robot, other, (point[0], point[1])))

    def _separate(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        a, b = (self._index.get(s, -1) for s in arbiter.shapes)
        self._touching_pairs.discard((min(a, b), max(a, b)))
        self._touching = None

    @property
    def poses(self) -> np.ndarray:
        """Robot poses ``(N, 3)`` rows ``(x, y, heading)`` (a fresh copy)."""
        return self.snapshot()[0]

    def snapshot(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Fresh copies of :attr:`poses`, :attr:`velocities` and :attr:`turn_rates` in one call.

        The core reads all three after every step; one compiled pass costs a third of three
        numpy copies.
        """
        n = self.num_robots
        poses, velocities, turn_rates = np.empty((n, 3)), np.empty((n, 2)), np.empty(n)
        split_states(self._states, poses, velocities, turn_rates)
        return poses, velocities, turn_rates

    @property
    def velocities(self) -> np.ndarray:
        """Robot velocities in the world frame, ``(N, 2)``."""
        return self._states[:, 3:5].copy()

    @property
    def turn_rates(self) -> np.ndarray:
        """Robot angular velocities, ``(N,)``."""
        return self._states[:, 5].copy()

    def step(self, actions: np.ndarray) -> list[ContactEvent]:
        """Track the normalized ``actions`` ``(N, 2)`` for one control step; return new contacts."""
        self._recent.append(np.array(actions, dtype=np.float64))
        if len(self._recent) == HISTORY_BLOCK_STEPS:  # one array per block: 4.6 MB per hour
            self._history += self._flushed()
        self.events = []
        setpoints = actions_to_setpoints(actions, self.robot.drive, self.limits)
        dt = self.sim.dt_s / self.sim.substeps
        omni = self.robot.drive == "omni"
        io = self._io
        for _ in range(self.sim.substeps):
            track_setpoints(self._states, setpoints, omni, self._accel_limits, dt, io.velocities)
            io.write()
            io.step(dt)
            self._substeps_done += 1
            io.read()
        return self.events

    def touching(self) -> np.ndarray:
        """Robots currently in contact with another robot, ``(N,)`` bool (read-only).

        Rebuilt only after a robot contact begins or ends; until then the same array.
        """
        if self._touching is None:
            mask = np.zeros(self.num_robots, dtype=bool)
            for a, b in self._touching_pairs:
                mask[a] = mask[b] = True
            self._touching = read_only(mask)
        return self._touching

    def disable(self, robot: int) -> None:
        """Take a robot out of play: it stops and no longer collides (``remove`` finish mode)."""
        self._history += [*self._flushed(), int(robot)]
        body = self._bodies[robot]
        for shape in body.shapes:
            shape.filter = _NO_COLLISION
        self._touching_pairs = {p for p in self._touching_pairs if robot not in p}
        self._touching = None
