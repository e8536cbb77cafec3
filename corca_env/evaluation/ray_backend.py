"""The ``ray`` backend of :func:`~corca_env.evaluation.runner.evaluate`: episodes as Ray tasks.

Each episode is one Ray task running :func:`~corca_env.evaluation.rollout.run_episode`, the
same function the process pool runs, so the episode files and the summary do not depend on the
backend. With no address a new local Ray starts for the run (on the loopback interface only,
even when a cluster runs on this machine) and stops after it; with one (``HOST:PORT`` of a
cluster's head, ``ray://HOST:PORT`` for Ray Client, which needs ``ray[client]``, or ``auto``)
the run connects to that cluster, whose nodes need the same corca-env installed. At most
``workers`` tasks are in flight, by default one per CPU that Ray reports.
"""

from __future__ import annotations

import contextlib
import logging
import os
import socket
from collections.abc import Generator, Iterable, Iterator
from types import ModuleType
from typing import Any

from corca_env.config import ConfigError
from corca_env.evaluation.rollout import EpisodeTask, run_episode

MISSING_RAY = (
    "--backend ray needs Ray, which is not installed; install the ray extra: "
    "pip install 'corca-env[ray]'"
)


def import_ray() -> ModuleType:
    """The ``ray`` module.

    Raises:
        ConfigError: If Ray is not installed (naming the extra to install).
    """
    try:
        import ray
    except ImportError:
        raise ConfigError(MISSING_RAY) from None
    return ray


def _host_port(address: str) -> tuple[str, int] | None:
    """``(host, port)`` of a ``HOST:PORT`` or ``ray://HOST:PORT`` address (None for ``auto``)."""
    text = address.removeprefix("ray://")
    host, sep, port = text.rpartition(":")
    if not sep or not port.isdigit():
        return None
    return host.strip("[]") or "127.0.0.1", int(port)


def _unreachable(address: str, cause: str) -> ConfigError:
    return ConfigError(
        f"--address {address}: no Ray cluster answers there ({cause}); start one with "
        "`ray start --head` and pass its address, or leave --address out for a local Ray"
    )


def _refused(address: str, cause: str) -> ConfigError:
    return ConfigError(
        f"--address {address}: Ray could not join that cluster ({cause}); if it uses token "
        "authentication (Ray's default), export RAY_AUTH_MODE=token and RAY_AUTH_TOKEN (from "
        "`ray get-auth-token` on its head)"
    )


def check_reachable(address: str, timeout_s: float = 5.0) -> None:
    """Fail fast, in one line, when nothing listens at ``address``'s host and port.

    Raises:
        ConfigError: If a TCP connection to the address cannot be opened.
    """
    target = _host_port(address)
    if target is None:
        return
    try:
        with socket.create_connection(target, timeout=timeout_s):
            pass
    except OSError as err:
        raise _unreachable(address, err.strerror or type(err).__name__) from None


@contextlib.contextmanager
def ray_session(address: str | None, workers: int | None) -> Iterator[int]:
    """Start (or connect to) Ray for the ``with`` block and yield the worker count.

    Args:
        address: A cluster address, or ``None`` for a local Ray of ``workers`` CPUs (all the
            machine's when ``workers`` is ``None``).
        workers: Tasks in flight at once; ``None``: the CPUs in Ray's resources.

    Raises:
        ConfigError: If Ray is missing or the address does not answer.
    """
    ray = import_ray()
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")  # no usage report from an eval
    options: dict[str, Any] = {"logging_level": logging.ERROR, "log_to_driver": True}
    if address:
        check_reachable(address)
        options["address"] = address
    else:  # a new Ray of our own, never an existing one found on this machine
        os.environ.setdefault("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")  # loopback only
        options.update(address="local", include_dashboard=False)
        if workers:
            options["num_cpus"] = workers
    try:
        ray.init(**options)
    except ImportError as err:  # ray:// without Ray Client's own packages
        raise ConfigError(
            f"--address {address}: Ray Client needs packages that are not installed ({err}); "
            "pip install 'ray[client]', or pass the head's HOST:PORT without ray://"
        ) from None
    except (ConnectionError, TimeoutError) as err:
        lines = str(err).splitlines()
        raise _refused(str(address), lines[0] if lines else type(err).__name__) from None
    try:
        cpus = int(ray.cluster_resources().get("CPU", 1))
        yield max(workers or cpus, 1)
    finally:
        ray.shutdown()


def run_tasks(tasks: Iterable[EpisodeTask], workers: int) -> Generator[dict[str, Any], None, None]:
    """Run every task as a Ray task (in an initialized Ray), yielding results as they finish.

    At most ``workers`` tasks are submitted at a time, so that a long queue neither floods the
    object store nor starts more episodes than the CPUs can run.
    """
    ray = import_ray()
    remote = ray.remote(num_cpus=1)(run_episode)
    queue = iter(tasks)
    pending = [remote.remote(task) for task in _take(queue, workers)]
    # Interrupted, the tasks in flight end with this driver's job at ``ray.shutdown()``; no
    # ``ray.cancel``: cancelling a task as it completes can crash Ray's core worker (seen with
    # Ray 2.61 on Ctrl-C).
    while pending:
        done, pending = ray.wait(pending, num_returns=1)
        pending += [remote.remote(task) for task in _take(queue, len(done))]
        for ref in done:
            yield ray.get(ref)


def _take(queue: Iterator[EpisodeTask], count: int) -> list[EpisodeTask]:
    return [task for _, task in zip(range(count), queue, strict=False)]
