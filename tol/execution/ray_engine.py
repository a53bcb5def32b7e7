"""The Ray engine: the executor interface on a Ray cluster (``pip install 'tol[ray]'``).

One Ray task per job, at most ``workers`` in flight (0: as many as the cluster has
CPUs), results read with ``ray.wait`` as they finish. Ray does not retry: a task whose
worker process or node died comes back as :class:`WorkerLost`, and the caller retries it
the way it retries a job of a broken local pool. Closing the executor cancels every
outstanding task and shuts Ray down if this executor started it.

Workers need tol: either the same environment on every node, or ``ship_package = true``,
which uploads this tol package with Ray's ``runtime_env`` (``py_modules``); tol's
dependencies must then be installed on the nodes.
"""

from __future__ import annotations

import contextlib
import itertools
import logging
import warnings
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import Any

from tol.core.errors import InputError
from tol.execution.base import JOB_THREADS, WorkerLost


def _ray() -> Any:
    try:
        import ray
    except ImportError:
        raise InputError("the Ray engine needs Ray: pip install 'tol[ray]'") from None
    return ray


def lost_errors(ray: Any) -> tuple[type[BaseException], ...]:
    """Ray's errors for a job that died with its worker, node or result, not by its own
    fault."""
    e = ray.exceptions
    return (e.WorkerCrashedError, e.NodeDiedError, e.LocalRayletDiedError, e.ObjectLostError,
            e.OutOfMemoryError, e.TaskCancelledError)


def _call(fn: Callable[[Any], Any], job: Any) -> Any:
    """The one Ray task: a job's function applied to it, in a worker."""
    return fn(job)


class RayExecutor:
    """Jobs as Ray tasks, on a cluster at ``address`` or on one started here."""

    def __init__(self, workers: int = 0, address: str = "", ship_package: bool = False) -> None:
        self.address = address
        self.ship_package = ship_package
        self._workers = workers
        self._started = False
        self._running: dict[Any, int] = {}
        self._remote: Any = None
        self.ray = self._connect()
        cluster = max(1, int(self.ray.cluster_resources().get("CPU", 1)))
        if workers > cluster:  # more jobs in flight would only queue, each one's data sent
            self.close()
            raise InputError(f"execution.workers: {workers} is more than the {cluster} CPUs of "
                             "the Ray cluster (0: one per CPU)")
        self.workers = workers or cluster

    def _connect(self) -> Any:
        ray = _ray()
        if ray.is_initialized():  # the caller's own Ray session: use it, leave it running
            if self.ship_package:
                warnings.warn("Ray was already initialised by the caller: ship_package is "
                              "ignored (pass runtime_env to ray.init instead)", stacklevel=3)
            return ray
        env = {"py_modules": [str(Path(__file__).resolve().parents[1])]} \
            if self.ship_package else None
        kw: dict[str, Any] = {"runtime_env": env, "logging_level": logging.WARNING,
                              "log_to_driver": False}
        _reachable(self.address)
        try:
            if self.address:
                ray.init(address=self.address, **kw)
            else:
                # "local": a Ray of our own, even if another one runs on this machine
                ray.init(address="local", num_cpus=self._workers or None,
                         include_dashboard=False, **kw)
        except (ConnectionError, ValueError, RuntimeError) as e:
            where = self.address or "a local Ray"
            raise InputError(f"cannot start or reach {where}: {e}") from None
        self._started = True
        return ray

    def _task(self) -> Any:
        if self._remote is None:  # exported to the cluster once
            self._remote = self.ray.remote(_call).options(num_cpus=JOB_THREADS, max_retries=0)
        return self._remote

    def map_unordered(self, fn: Callable[[Any], Any],
                      jobs: Iterable[Any]) -> Iterator[tuple[int, Any]]:
        task = self._task()
        fn_ref = self.ray.put(fn)  # any picklable callable (a partial too), sent once
        queue = enumerate(jobs)
        try:
            while True:
                for i, job in itertools.islice(queue, self.workers - len(self._running)):
                    self._running[task.remote(fn_ref, job)] = i
                if not self._running:
                    return
                (ref,), _ = self.ray.wait(list(self._running), num_returns=1)
                i = self._running.pop(ref)
                yield i, self._result(ref)
        finally:
            self.cancel()

    def _result(self, ref: Any) -> Any:
        ray = self.ray
        try:
            return ray.get(ref)
        except lost_errors(ray) as e:
            return WorkerLost(f"{type(e).__name__}: {str(e).splitlines()[0]}")
        except ray.exceptions.RayTaskError as e:  # the job's own exception, as it was raised
            return e.cause if isinstance(e.cause, Exception) else e
        except Exception as e:
            return e

    def cancel(self) -> None:
        """Cancel every task still queued or running."""
        for ref in self._running:
            with contextlib.suppress(Exception):  # already finished, or its worker is gone
                self.ray.cancel(ref, force=True)
        self._running.clear()

    def close(self) -> None:
        self.cancel()
        if self._started:
            self.ray.shutdown()
            self._started = False


REACH_SECONDS = 5.0  # how long a cluster's address may take to accept a connection


def _reachable(address: str) -> None:
    """A ``host:port`` (or ``ray://host:port``) that accepts no connection is one line at
    once: Ray itself would wait for it for minutes."""
    import socket

    hostport = address.removeprefix("ray://")
    host, _, port = hostport.rpartition(":")
    if not host or not port.isdigit():  # "auto", or no port: Ray resolves it
        return
    try:
        socket.create_connection((host, int(port)), timeout=REACH_SECONDS).close()
    except OSError as e:
        raise InputError(f"cannot start or reach the Ray cluster at {address}: "
                         f"{e.strerror or e}") from None
