"""Robot vision: the angle to a target (or to another robot) from the core's camera.

As in the paper: a fast colour ROI search, HOG features of each ROI, a linear SVM per
kind of object, and the angle from the detection's pixel columns.

- :mod:`tol.vision.camera`: offscreen renders of a robot's camera, the angle formula;
- :mod:`tol.vision.detect`: ROI search, HOG, classification;
- :mod:`tol.vision.dataset`: labelled renders of the project's worlds;
- :mod:`tol.vision.train`: training, held-out evaluation, model files;
- :mod:`tol.vision.sensor`: :class:`CameraSensor` for closed-loop trials.
"""

from __future__ import annotations

from tol.core.lazy import exports

# imported on first use, so that the command line (which needs only the kinds) stays cheap
_EXPORTS = {
    "angle_from_column": "tol.vision.camera", "column_from_angle": "tol.vision.camera",
    "KINDS": "tol.vision.settings", "Box": "tol.vision.detect", "Detection": "tol.vision.detect",
    "VisionModel": "tol.vision.detect", "detect": "tol.vision.detect",
    "find_rois": "tol.vision.detect", "CameraSensor": "tol.vision.sensor",
    "MODEL_PATH": "tol.vision.settings", "evaluate": "tol.vision.train",
    "load_model": "tol.vision.train", "save_model": "tol.vision.train",
    "train": "tol.vision.train",
}
__all__ = sorted(_EXPORTS)
__getattr__ = exports('tol.vision', _EXPORTS)
