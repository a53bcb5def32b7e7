"""Robot vision: the angle to a target (or to another robot) from the core's camera.

As in the paper: a fast colour ROI search, HOG features of each ROI, a linear SVM per
kind of object, and the angle from the detection's pixel columns.

- :mod:`tol.vision.camera`: offscreen renders of a robot's camera, the angle formula;
- :mod:`tol.vision.detect`: ROI search, HOG, classification;
- :mod:`tol.vision.dataset`: labelled renders of the project's worlds;
- :mod:`tol.vision.train`: training, held-out evaluation, model files;
- :mod:`tol.vision.sensor`: :class:`CameraSensor` for closed-loop trials.
"""

from tol.vision.camera import angle_from_column, column_from_angle
from tol.vision.detect import KINDS, Box, Detection, VisionModel, detect, find_rois
from tol.vision.sensor import CameraSensor
from tol.vision.train import MODEL_PATH, evaluate, load_model, save_model, train

__all__ = [
    "KINDS",
    "MODEL_PATH",
    "Box",
    "CameraSensor",
    "Detection",
    "VisionModel",
    "angle_from_column",
    "column_from_angle",
    "detect",
    "evaluate",
    "find_rois",
    "load_model",
    "save_model",
    "train",
]
