"""Mature life and the generations: reproduction, inheritance, selection and the loop.

The names below are imported on first use, so that importing a small part of this
package (the executors, say, as every command line does) stays cheap.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "ExecutionConfig": "tol.evolution.executor",
    "make_executor": "tol.evolution.executor",
    "ExperimentConfig": "tol.evolution.experiment",
    "load_experiment": "tol.evolution.experiment",
    "evolve": "tol.evolution.loop",
}
__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name not in _EXPORTS:
        raise AttributeError(f"module 'tol.evolution' has no attribute {name!r}")
    return getattr(importlib.import_module(_EXPORTS[name]), name)
