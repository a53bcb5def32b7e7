"""Bodies: a genome placed in 3-D, with its joints in the robot's frame of reference."""

from tol.body.frame import couplings, frame_of_reference
from tol.body.hardware import HARDWARE, Hardware
from tol.body.layout import Body, BodyError, Box, Joint, build_body

__all__ = [
    "HARDWARE",
    "Body",
    "BodyError",
    "Box",
    "Hardware",
    "Joint",
    "build_body",
    "couplings",
    "frame_of_reference",
]
