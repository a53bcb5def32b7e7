"""Bodies: a genome placed in 3-D, with its joints in the robot's frame of reference.

The names below are imported on first use (networkx and numpy with them), so that a
command's help loads neither.
"""

from __future__ import annotations

from tol.core.lazy import exports

_EXPORTS = {
    "HARDWARE": "tol.body.hardware", "Hardware": "tol.body.hardware", "Body": "tol.body.layout",
    "BodyError": "tol.body.layout", "Box": "tol.body.layout", "Joint": "tol.body.layout",
    "build_body": "tol.body.layout", "couplings": "tol.body.frame",
    "frame_of_reference": "tol.body.frame"}
__all__ = sorted(_EXPORTS)
__getattr__ = exports('tol.body', _EXPORTS)
