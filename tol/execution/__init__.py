"""Where the work runs: serial, local processes or a Ray cluster, behind one interface.

Used by evolution (newborns), comparisons and studies (learning runs). The names below
are imported on first use.
"""

from __future__ import annotations

from tol.core.lazy import exports

_EXPORTS = {
    "JOB_THREADS": "tol.execution.base", "ExecutionConfig": "tol.execution.base",
    "Executor": "tol.execution.base", "WorkerLost": "tol.execution.base",
    "make_executor": "tol.execution.engines",
}
__all__ = sorted(_EXPORTS)
__getattr__ = exports("tol.execution", _EXPORTS)
