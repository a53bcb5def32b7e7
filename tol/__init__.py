"""tol: the Triangle of Life for modular robots.

The package follows the data flow of a robot's life:
genome -> body -> sim (MuJoCo model) -> brain -> trial -> learn -> evolution,
with vision, scenario and db beside it.
"""

__version__ = "0.1.0"

import os as _os

# Rendering is always offscreen; MuJoCo reads this when it is first imported.
_os.environ.setdefault("MUJOCO_GL", "egl")
