"""Batched reads and writes of every body's state, into and out of numpy arrays without copies.

``pymunk.batch.get_space_bodies`` / ``set_space_bodies`` allocate a C struct and look up a C
function on every call. The world calls them twice per physics substep, eight times per control
step, and there that overhead (~1 µs a call) outweighed the physics of a quiet step. A
:class:`BodyIO` builds both structs once, on pymunk's batch C functions, and checks itself
against the public API when it is built; with a pymunk whose internals differ it falls back to
the public functions (same numbers, slower).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pymunk
import pymunk.batch

STATE_FIELDS = (
    pymunk.batch.BodyFields.ANGLE
    | pymunk.batch.BodyFields.POSITION
    | pymunk.batch.BodyFields.VELOCITY
    | pymunk.batch.BodyFields.ANGULAR_VELOCITY
)
"""Fields read: rows ``(heading, x, y, vx, vy, w)``."""
VELOCITY_FIELDS = pymunk.batch.BodyFields.VELOCITY | pymunk.batch.BodyFields.ANGULAR_VELOCITY
"""Fields written: rows ``(vx, vy, w)``."""
_FLOAT_BYTES = np.dtype(np.float64).itemsize
_CHANGED = "BodyIO: the space's bodies changed after it was built (build a new BodyIO)"


class BodyIO:
    """Reads every body's state into :attr:`states` and writes :attr:`velocities` to the bodies.

    Rows follow pymunk's body order: the robots first, then the static body (whose row is
    written as zeros and read but never used). pymunk reallocates a buffer that a read fills to
    the last element, which would pull the memory from under :attr:`states`; two spare rows keep
    every read of a fixed set of bodies clear of that, and let a read that finds one body more
    raise before anything is reallocated.

    Args:
        space: The space; its set of bodies must not change afterwards.
    """

    def __init__(self, space: pymunk.Space) -> None:
        probe = pymunk.batch.Buffer()
        pymunk.batch.get_space_bodies(space, STATE_FIELDS, probe)
        rows = len(probe.float_buf()) // (6 * _FLOAT_BYTES)
        self._space = space
        self._floats = rows * 6
        self.states = np.zeros((rows + 2, 6))
        self.velocities = np.zeros((rows + 1, 3))  # a spare row: never read past the end
        self._state_buffer = pymunk.batch.Buffer()
        self._state_buffer.set_float_buf(self.states.reshape(-1))
        self._velocity_buffer = pymunk.batch.Buffer()
        self._velocity_buffer.set_float_buf(self.velocities.reshape(-1))
        self._direct = _DirectCalls.build(
            space, self._state_buffer, self._velocity_buffer, self._floats
        )
        self.read()
        expected = np.frombuffer(probe.float_buf(), dtype=np.float64).reshape(-1, 6)
        if self._direct is not None and not np.array_equal(self.states[:rows], expected):
            self._direct = None  # pymunk's internals differ from what this was written for
            self.read()

    @property
    def direct(self) -> bool:
        """Whether the allocation-free path is in use (False: the public batch functions)."""
        return self._direct is not None

    def read(self) -> None:
        """Refresh :attr:`states` in place from the bodies.

        Raises:
            RuntimeError: If the space's bodies changed since this was built.
        """
        if self._direct is not None:
            self._direct.read()
            return
        self._state_buffer.clear()
        pymunk.batch.get_space_bodies(self._space, STATE_FIELDS, self._state_buffer)
        if len(self._state_buffer.float_buf()) != self._floats * _FLOAT_BYTES:
            raise RuntimeError(_CHANGED)

    def write(self) -> None:
        """Set every body's velocity and turn rate from :attr:`velocities`."""
        if self._direct is not None:
            self._direct.write()
            return
        pymunk.batch.set_space_bodies(self._space, VELOCITY_FIELDS, self._velocity_buffer)

    def step(self, dt: float) -> None:
        """Advance the space by ``dt``: ``Space.step`` without its per-call Python bookkeeping.

        The bookkeeping (checking newly added bodies, adding and removing what callbacks queued,
        post-step callbacks) has nothing to do in a world whose callbacks only record contacts;
        the public step runs whenever it would have (bodies to check), and queued work raises.

        Raises:
            RuntimeError: If a collision callback queued an addition, removal or post-step call.
        """
        space = self._space
        if self._direct is None or space.threaded or space._bodies_to_check:
            space.step(dt)
            return
        space._locked = True
        try:
            self._direct.step(dt)
        finally:
            space._locked = False
        if space._add_later or space._remove_later or space._post_step_callbacks:
            raise RuntimeError("BodyIO.step: a callback queued space changes; use Space.step")


class _DirectCalls:
    """pymunk's batch C iterators called with structs built once (pymunk 7 internals)."""

    def __init__(
        self, ffi: Any, lib: Any, space: pymunk.Space, state: Any, velocity: Any, floats: int
    ) -> None:
        self._floats = floats
        self._each = lib.cpSpaceEachBody
        self._cp_step = lib.cpSpaceStep
        self._space = space._space
        self._get = ffi.addressof(lib, "pmSpaceBodyGetIteratorFuncBatched")
        self._set = ffi.addressof(lib, "pmSpaceBodySetIteratorFuncBatched")
        self._get_data = _batched_data(ffi, STATE_FIELDS, state)
        self._set_data = _batched_data(ffi, VELOCITY_FIELDS, velocity)
        self._state_array = state._float_arr
        self._velocity_array = velocity._float_arr

    @classmethod
    def build(
        cls,
        space: pymunk.Space,
        state: pymunk.batch.Buffer,
        velocity: pymunk.batch.Buffer,
        floats: int,
    ) -> _DirectCalls | None:
        """The direct path, or None where this pymunk lacks the internals it uses."""
        try:
            from pymunk._chipmunk_cffi import ffi, lib

            return cls(ffi, lib, space, state, velocity, floats)
        except (ImportError, AttributeError, TypeError):
            return None

    def read(self) -> None:
        self._state_array.num = 0  # what Buffer.clear() does: refill from the first element
        self._each(self._space, self._get, self._get_data)
        if self._state_array.num != self._floats:
            raise RuntimeError(_CHANGED)

    def step(self, dt: float) -> None:
        self._cp_step(self._space, dt)

    def write(self) -> None:
        self._velocity_array.num = 0  # the setter consumes the array from its first element
        self._each(self._space, self._set, self._set_data)


def _batched_data(ffi: Any, fields: pymunk.batch.BodyFields, buffer: Any) -> Any:
    data = ffi.new("pmBatchedData *")
    data.fields = fields.value
    data.floatArray = buffer._float_arr
    data.intArray = buffer._int_arr
    return data
