"""MUJOCO_GL, the offscreen rendering back end: set before MuJoCo is first imported, and a
value MuJoCo refuses kept from stopping the commands that never render.

MuJoCo raises on import under a MUJOCO_GL it does not know (``bogus``), so every command
would fail, ``tol --version`` included. :func:`install` (run by ``import tol``) makes
that refusal the concern of rendering alone: under such a value, and only then, the one
MuJoCo module that raises is loaded again as if rendering were disabled, and why is kept
in :data:`problem` for :func:`tol.sim.render.renderer` to report in one line. Under a
value MuJoCo takes (or none: EGL is chosen), ``import tol`` leaves the import system as
it was.
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import os
import platform
import sys
from types import ModuleType

GL_MODULE = "mujoco.rendering.classic.gl_context"  # where MuJoCo reads MUJOCO_GL
# The values MuJoCo's GL module takes on this platform (any other gets the fallback, which
# does nothing where MuJoCo takes the value after all, as a newer MuJoCo might)
TAKEN = frozenset({"disable", "disabled", "off", "false", "0", "enable", "enabled", "on",
                   "true", "1", "glfw", "", *{"Linux": ("glx", "egl", "osmesa"),
                                              "Windows": ("wgl",), "Darwin": ("cgl",)}.get(
                                                  platform.system(), ())})
problem: str | None = None  # why nothing can be rendered here, once MuJoCo said so


class _Fallback(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds :data:`GL_MODULE` as usual; loads it without rendering if it refuses."""

    def find_spec(self, name: str, path: object = None,
                  target: object = None) -> importlib.machinery.ModuleSpec | None:
        if name != GL_MODULE:
            return None
        spec = importlib.machinery.PathFinder.find_spec(name, path)  # type: ignore[arg-type]
        if spec is None or spec.loader is None:
            return None
        self._loader = spec.loader
        spec.loader = self
        return spec

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType | None:
        return None

    def exec_module(self, module: ModuleType) -> None:
        global problem
        try:
            self._loader.exec_module(module)  # type: ignore[attr-defined]
        except RuntimeError as e:  # "invalid value for environment variable MUJOCO_GL"
            problem = str(e)
            chosen = os.environ["MUJOCO_GL"]
            os.environ["MUJOCO_GL"] = "disable"  # for this module only: workers see it as set
            try:
                self._loader.exec_module(module)  # type: ignore[attr-defined]
            finally:
                os.environ["MUJOCO_GL"] = chosen


def install() -> None:
    """Choose EGL unless the user chose, and install the fallback before MuJoCo loads if
    MuJoCo would refuse the value chosen."""
    os.environ.setdefault("MUJOCO_GL", "egl")  # rendering is always offscreen
    if os.environ["MUJOCO_GL"].lower().strip() in TAKEN:
        return
    if GL_MODULE not in sys.modules and not any(isinstance(f, _Fallback) for f in sys.meta_path):
        sys.meta_path.insert(0, _Fallback())
