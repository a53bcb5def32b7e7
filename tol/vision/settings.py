"""What the vision commands are sized by, apart from the detectors (numpy, OpenCV), so that
a command's help shows them without loading those: the kinds of object the camera's
detectors find, the scenes a model is trained and evaluated on, and the shipped model."""

from pathlib import Path

KINDS = ("target", "robot")
MODEL_PATH = Path(__file__).resolve().parents[1] / "data" / "vision_model.npz"
TRAIN_SCENES = 1500  # per kind, for the shipped model
EVAL_SCENES = 600  # per kind
