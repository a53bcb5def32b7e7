"""The camera as a closed-loop sensor: render the robot's own view, detect, give alpha.

:class:`CameraSensor` follows :class:`tol.trial.closed_loop.Sensor`, so it replaces the
:class:`~tol.trial.closed_loop.OracleSensor` in ``run_closed_loop`` as it is.

The observer's own geoms are left out of its picture by default (``exclude="self"``).
That is not cosmetic: babyA has a hinge on the core's front face, right where the
camera sits; without the exclusion that white hinge and the blue bricks beside it fill
the middle of the view, and a target 1 m straight ahead is not seen at all (None
instead of 0 degrees). The real robot's camera looks past its mounting.

Cost per call (render + detection), measured on this 2-core machine with software GL
(llvmpipe) in 3-s closed-loop runs of each seed robot walking with a target in view:
4.5-4.7 ms at 160x120 (detection itself is under 1 ms); 9.5-11.5 ms with
``shadows=True``; 6.5-7 ms at 320x240. The first call also creates the renderer,
~0.25-0.3 s, once per sensor and model.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from tol.sim.model import RobotHandle
from tol.sim.render import check_size
from tol.vision.camera import DEFAULT_HEIGHT, DEFAULT_WIDTH, RobotCamera, subtree_geoms
from tol.vision.detect import Detection, VisionModel, detect
from tol.vision.settings import KINDS
from tol.vision.train import load_model

EXCLUDE = ("self", None)


@dataclass
class CameraSensor:
    """Alpha in degrees to the best detection of ``kind`` in the robot's camera, or None.

    ``model`` defaults to the shipped one. ``exclude="self"`` hides the observing robot's
    own body from its camera; ``None`` renders everything. ``last`` holds the detections
    of the latest call (best first), for inspection.
    """

    kind: str = "target"
    model: VisionModel | None = None
    width: int = DEFAULT_WIDTH
    height: int = DEFAULT_HEIGHT
    exclude: str | None = "self"
    shadows: bool = False
    last: list[Detection] = field(default_factory=list, repr=False)
    _camera: RobotCamera | None = field(default=None, repr=False)
    _hidden: dict[int, np.ndarray] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"kind must be one of {KINDS}, not {self.kind!r}")
        if self.exclude not in EXCLUDE:
            raise ValueError(f"exclude must be 'self' or None, not {self.exclude!r}")
        check_size(self.width, self.height, "the camera image")
        if self.model is None:
            self.model = load_model()
        if self.kind not in self.model.classifiers:
            raise ValueError(f"the vision model has no classifier for {self.kind!r}")

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData,
                 robot: RobotHandle) -> float | None:
        image = self.image(model, data, robot)
        self.last = detect(image, self.kind, self.model)
        return self.last[0].alpha if self.last else None

    def image(self, model: mujoco.MjModel, data: mujoco.MjData,
              robot: RobotHandle) -> np.ndarray:
        """What the robot's camera sees now (RGB), as the sensor sees it."""
        if self._camera is None or self._camera.model is not model:
            self.close()
            self._camera = RobotCamera(model, self.width, self.height, self.shadows)
            self._hidden = {}
        hide = None
        if self.exclude == "self":
            hide = self._hidden.get(robot.root)
            if hide is None:
                hide = self._hidden[robot.root] = subtree_geoms(model, robot.root)
        return self._camera.render(data, robot.camera, hide)

    def close(self) -> None:
        """Free the renderer (it is also freed when the sensor is garbage collected)."""
        if self._camera is not None:
            self._camera.close()
            self._camera = None

    def __enter__(self) -> CameraSensor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
