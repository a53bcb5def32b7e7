"""Package faces that import their parts on first use.

A package's ``__init__`` re-exports its main names for Python users; importing them all
eagerly would load MuJoCo, SciPy and OpenCV for every ``tol --help``. A package instead
lists where each name lives and gets its ``__getattr__`` from :func:`exports`.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Any


def exports(package: str, names: dict[str, str]) -> Callable[[str], Any]:
    """A module ``__getattr__`` that imports ``names[name]`` (a module path) on first use."""

    def __getattr__(name: str) -> Any:
        if name not in names:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        return getattr(importlib.import_module(names[name]), name)

    return __getattr__
