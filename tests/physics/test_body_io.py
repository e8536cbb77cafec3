import numpy as np
import pymunk
import pymunk.batch
import pytest
from pymunk._chipmunk_cffi import ffi

from corca_env.physics import body_io
from corca_env.physics.body_io import STATE_FIELDS, VELOCITY_FIELDS, BodyIO


def _space(count: int) -> pymunk.Space:
    space = pymunk.Space()
    for k in range(count):
        body = pymunk.Body(1.0, 1.0)
        body.position = (0.5 * k, -0.25 * k)
        body.angle = 0.1 * k
        body.velocity = (0.01 * k, 0.02)
        body.angular_velocity = -0.3 * k
        space.add(body, pymunk.Circle(body, 0.1))
    return space


def _public_state(space: pymunk.Space) -> np.ndarray:
    buffer = pymunk.batch.Buffer()
    pymunk.batch.get_space_bodies(space, STATE_FIELDS, buffer)
    return np.frombuffer(buffer.float_buf(), dtype=np.float64).reshape(-1, 6)


def test_the_direct_path_is_in_use_with_the_pinned_pymunk() -> None:
    assert BodyIO(_space(3)).direct  # if this fails, pymunk changed and the env got slower


def test_reads_match_the_public_batch_api_after_steps() -> None:
    space = _space(5)
    io = BodyIO(space)
    for _ in range(3):
        space.step(0.025)
        io.read()
        expected = _public_state(space)
        np.testing.assert_array_equal(io.states[: len(expected)], expected)


def test_writes_set_every_body_velocity_each_time() -> None:
    space = _space(4)
    io = BodyIO(space)
    for offset in (0.0, 100.0):  # a second write consumes the array from its start again
        io.velocities[:] = offset + np.arange(io.velocities.size, dtype=float).reshape(-1, 3)
        io.write()
        check = pymunk.batch.Buffer()
        pymunk.batch.get_space_bodies(space, VELOCITY_FIELDS, check)
        got = np.frombuffer(check.float_buf(), dtype=np.float64).reshape(-1, 3)
        np.testing.assert_array_equal(got, io.velocities[: len(got)])
        assert {body.angular_velocity for body in space.bodies} == set(io.velocities[:-1, 2])


def test_the_public_fallback_reads_and_writes_the_same(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(body_io._DirectCalls, "build", classmethod(lambda cls, *args: None))
    space = _space(3)
    io = BodyIO(space)
    assert not io.direct
    io.velocities[:] = 0.5
    io.write()
    space.step(0.025)
    io.read()
    expected = _public_state(space)
    np.testing.assert_array_equal(io.states[: len(expected)], expected)
    assert {tuple(body.velocity) for body in space.bodies} == {(0.5, 0.5)}


@pytest.mark.parametrize("direct", [True, False])
def test_a_body_added_afterwards_raises_instead_of_reading_wrong_rows(
    monkeypatch: pytest.MonkeyPatch, direct: bool
) -> None:
    if not direct:
        monkeypatch.setattr(body_io._DirectCalls, "build", classmethod(lambda cls, *args: None))
    space = _space(3)
    io = BodyIO(space)
    states = io.states
    body = pymunk.Body(1.0, 1.0)
    space.add(body, pymunk.Circle(body, 0.1))
    with pytest.raises(RuntimeError, match="bodies changed"):
        io.read()
    pointer = int(ffi.cast("uintptr_t", io._state_buffer._float_arr.arr))
    assert io.states is states and pointer == states.ctypes.data  # pymunk did not reallocate it
