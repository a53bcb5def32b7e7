"""Choosing the engine an :class:`~tol.execution.base.ExecutionConfig` names."""

from __future__ import annotations

from tol.execution.base import ExecutionConfig, Executor
from tol.execution.local import ProcessExecutor, SerialExecutor


def make_executor(execution: ExecutionConfig) -> Executor:
    """The configured engine; locally, serial for one worker, processes for more."""
    if execution.engine == "ray":
        from tol.execution.ray_engine import RayExecutor
        return RayExecutor(execution.workers, execution.address, execution.ship_package)
    if execution.processes == 1:
        return SerialExecutor()
    return ProcessExecutor(execution.processes)
