"""tol: the Triangle of Life for modular robots.

The package follows the data flow of a robot's life:
genome -> body -> sim (MuJoCo model) -> brain -> trial -> learn -> evolution,
with vision, scenario and db beside it.
"""

__version__ = "0.1.0"

from tol.sim import gl as _gl

_gl.install()  # MUJOCO_GL, before MuJoCo is first imported
