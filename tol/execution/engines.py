"""The engines, and making the one an :class:`~tol.execution.base.ExecutionConfig` names."""

from __future__ import annotations

from tol.core.errors import InputError
from tol.core.registry import call_user
from tol.execution.base import ENGINES, ExecutionConfig, Executor
from tol.execution.local import ProcessExecutor, SerialExecutor


def local(execution: ExecutionConfig) -> Executor:
    """Processes on this machine; with one worker, the jobs run in this process."""
    return SerialExecutor() if execution.processes == 1 else ProcessExecutor(execution.processes)


def ray(execution: ExecutionConfig) -> Executor:
    """A Ray cluster, started here or reached at ``address`` (pip install 'tol[ray]')."""
    from tol.execution.ray_engine import RayExecutor  # here: only Ray runs need Ray

    return RayExecutor(execution.workers, execution.address, execution.ship_package)


def make_executor(execution: ExecutionConfig) -> Executor:
    """The configured engine; one line if its name is unknown; one of the user's must give
    something that runs jobs (``map_unordered`` and ``close``)."""
    try:
        make, source = ENGINES.resolve(execution.engine)
    except InputError as e:
        raise InputError(f"execution.engine: {e}") from None
    if source.module is None:
        return make(execution)
    executor = call_user(f"execution engine {execution.engine}", make, execution)
    if not all(callable(getattr(executor, m, None)) for m in ("map_unordered", "close")):
        raise InputError(f"execution engine {execution.engine} gave "
                         f"{type(executor).__name__}, not an executor (map_unordered, close)")
    return executor
