"""The core's camera, as built (a Raspberry Pi camera v2): every fact about it, once.

Its horizontal field of view is 62.2 degrees (the camera's data sheet), so the steering's
beta, half of it, is 31.1 degrees; MuJoCo cameras take the vertical field of view, which
follows from the aspect of the image. Robots render their camera at a small size
(what the detector is trained on); the real sensor has 3280 x 2464 pixels.
"""

from __future__ import annotations

import math

HFOV_DEG = 62.2  # horizontal field of view, degrees
BETA_DEG = HFOV_DEG / 2  # the steering's beta: half the field of view
ASPECT = 4 / 3  # the sensor's width over height
IMAGE_SIZE = (160, 120)  # pixels of a robot's rendered camera image (width, height)
NEAR_CLIP = 0.01  # m; MuJoCo's default (1 % of a 20-m world's extent) hid nearby robots
NAME = "camera"  # the core's camera in a model


def vertical_fov(hfov_deg: float = HFOV_DEG, aspect: float = ASPECT) -> float:
    """MuJoCo cameras take the vertical field of view; the paper gives the horizontal."""
    return math.degrees(2 * math.atan(math.tan(math.radians(hfov_deg) / 2) / aspect))
