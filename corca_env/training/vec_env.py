"""SB3 ``VecEnv`` over env copies with one slot per robot: parameter sharing across robots.

``num_envs = sum of the robots of every copy``; slot ``k`` of copy ``c`` is robot ``k`` of that
copy, and all slots act through the same SB3 policy. Each copy steps in this process or in its
own subprocess (multiprocessing pipes, ``spawn`` or ``forkserver``). Episode conventions (auto
reset, ``terminal_observation``, ``TimeLimit.truncated``, ``remove`` mode) are those of
:mod:`corca_env.training.copies`. Wall time spent in :meth:`reset`, :meth:`step_async` and
:meth:`step_wait` is summed in :attr:`CorcaVecEnv.env_time_s`, to report the env's share of
training time.
"""

from __future__ import annotations

import multiprocessing
import time
from collections.abc import Sequence
from multiprocessing.context import BaseContext
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import (
    VecEnv,
    VecEnvIndices,
    VecEnvObs,
    VecEnvStepReturn,
)

from corca_env.training.copies import CopyRunner, EnvSpec, StepArrays, worker


class _LocalCopy:
    """A copy stepped in this process."""

    def __init__(self, spec: EnvSpec) -> None:
        self.runner = CopyRunner(spec)
        self._result: Any = None

    def request(self, command: str, data: Any = None) -> None:
        """Start ``command`` (run at once here; :meth:`result` returns its value)."""
        runner = self.runner
        self._result = None
        if command == "step":
            self._result = runner.step(data)
        elif command == "reset":
            self._result = runner.reset()
        elif command == "seed":
            runner.seed(data)
        elif command == "get_attr":
            self._result = getattr(runner.env, data)
        elif command == "set_attr":
            setattr(runner.env, data[0], data[1])
        elif command == "env_method":
            self._result = getattr(runner.env, data[0])(*data[1], **data[2])
        elif command == "close":
            runner.env.close()

    def result(self) -> Any:
        """The value of the last request."""
        return self._result


class _RemoteCopy:
    """A copy stepped by :func:`corca_env.training.copies.worker` in a subprocess."""

    def __init__(self, spec: EnvSpec, context: BaseContext) -> None:
        self._remote, work_remote = context.Pipe()
        self._process = context.Process(  # type: ignore[attr-defined]
            target=worker, args=(work_remote, self._remote, spec), daemon=True
        )
        self._process.start()
        work_remote.close()

    def request(self, command: str, data: Any = None) -> None:
        """Send ``command`` to the worker without waiting."""
        self._remote.send((command, data))

    def result(self) -> Any:
        """Wait for the worker's answer to the last request."""
        return self._remote.recv()

    def join(self) -> None:
        """Wait for the worker process to exit."""
        self._process.join(timeout=10)
        if self._process.is_alive():
            self._process.terminate()
        self._remote.close()


class CorcaVecEnv(VecEnv):
    """Every robot of every env copy as one SB3 env slot.

    Args:
        specs: One :class:`EnvSpec` per copy (copies may differ in scenario, not in spaces).
        subprocess: Step each copy in its own process.
        start_method: ``spawn`` or ``forkserver`` (subprocess mode only).
    """

    def __init__(
        self, specs: Sequence[EnvSpec], subprocess: bool = False, start_method: str = "spawn"
    ) -> None:
        if not specs:
            raise ValueError("CorcaVecEnv needs at least one EnvSpec")
        if start_method not in ("spawn", "forkserver"):
            raise ValueError(f"start_method={start_method!r}: expected 'spawn' or 'forkserver'")
        probes = [spec.build() for spec in specs]
        sizes = [p.num_robots for p in probes]
        observation_space = probes[0].observation_space(probes[0].possible_agents[0])
        action_space = probes[0].action_space(probes[0].possible_agents[0])
        for spec, probe in zip(specs, probes, strict=True):
            same = probe.observation_space(probe.possible_agents[0]) == observation_space
            probe.close()
            if not same:
                raise ValueError(f"copy {spec.scenario!r} has another observation space")
        self.specs = tuple(specs)
        self.subprocess = subprocess
        self.env_time_s = 0.0
        self._bounds = np.cumsum([0, *sizes])
        self._copy_of_slot = np.repeat(np.arange(len(specs)), sizes)
        self._copies: list[_LocalCopy | _RemoteCopy]
        if subprocess:
            context = multiprocessing.get_context(start_method)
            self._copies = [_RemoteCopy(spec, context) for spec in specs]
        else:
            self._copies = [_LocalCopy(spec) for spec in specs]
        self._closed = False
        super().__init__(int(self._bounds[-1]), observation_space, action_space)

    @property
    def num_copies(self) -> int:
        """Number of env copies."""
        return len(self._copies)

    def _all(self, command: str, data: Sequence[Any] | None = None) -> list[Any]:
        """Send ``command`` to every copy (data per copy), then collect the answers in order."""
        for c, copy in enumerate(self._copies):
            copy.request(command, None if data is None else data[c])
        return [copy.result() for copy in self._copies]

    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        """Copy ``c`` is reset with ``seed + c`` at the next :meth:`reset`; returns per slot.

        ``None`` draws a fresh base seed from the OS entropy pool.
        """
        if seed is None:
            seed = int(np.random.SeedSequence().generate_state(1)[0])
        copy_seeds = [seed + c for c in range(self.num_copies)]
        self._all("seed", copy_seeds)
        return [copy_seeds[c] for c in self._copy_of_slot]

    def reset(self) -> VecEnvObs:
        """Reset every copy (with the seeds of :meth:`seed`, once) and return all slots."""
        started = time.perf_counter()
        observations = np.concatenate(self._all("reset"))
        self.reset_infos = [{} for _ in range(self.num_envs)]
        self.env_time_s += time.perf_counter() - started
        return observations

    def step_async(self, actions: np.ndarray) -> None:
        """Send each copy its slots' actions."""
        started = time.perf_counter()
        actions = np.asarray(actions)
        for c, copy in enumerate(self._copies):
            copy.request("step", actions[self._bounds[c] : self._bounds[c + 1]])
        self.env_time_s += time.perf_counter() - started

    def step_wait(self) -> VecEnvStepReturn:
        """Collect every copy's step (copies reset themselves when all their agents are done)."""
        started = time.perf_counter()
        results: list[StepArrays] = [copy.result() for copy in self._copies]
        observations = np.concatenate([r[0] for r in results])
        rewards = np.concatenate([r[1] for r in results])
        dones = np.concatenate([r[2] for r in results])
        infos = [info for r in results for info in r[3]]
        self.env_time_s += time.perf_counter() - started
        return observations, rewards, dones, infos

    def close(self) -> None:
        """Close every copy and end the worker processes."""
        if self._closed:
            return
        self._closed = True
        self._all("close")
        for copy in self._copies:
            if isinstance(copy, _RemoteCopy):
                copy.join()

    def _per_copy(self, indices: VecEnvIndices) -> tuple[list[int], list[int]]:
        slots = list(self._get_indices(indices))
        return slots, sorted({int(self._copy_of_slot[s]) for s in slots})

    def _ask(self, indices: VecEnvIndices, command: str, data: Any) -> list[Any]:
        """Run ``command`` once per copy touched by ``indices``; one answer per slot."""
        slots, copies = self._per_copy(indices)
        for c in copies:
            self._copies[c].request(command, data)
        answers = {c: self._copies[c].result() for c in copies}
        return [answers[int(self._copy_of_slot[s])] for s in slots]

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """The attribute of the env copy behind each slot."""
        return self._ask(indices, "get_attr", attr_name)

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        """Set the attribute on each copy behind ``indices`` (once per copy)."""
        self._ask(indices, "set_attr", (attr_name, value))

    def env_method(
        self,
        method_name: str,
        *method_args: Any,
        indices: VecEnvIndices = None,
        **method_kwargs: Any,
    ) -> list[Any]:
        """Call a method of each copy behind ``indices`` once; its result is repeated per slot."""
        return self._ask(indices, "env_method", (method_name, method_args, method_kwargs))

    def env_is_wrapped(
        self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None
    ) -> list[bool]:
        """Always False: copies are PettingZoo envs, never wrapped in Gymnasium wrappers."""
        return [False for _ in self._get_indices(indices)]
