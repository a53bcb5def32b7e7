"""Things in the world besides robots: targets and scripted movers (mocap bodies)."""

from __future__ import annotations

import mujoco

RED = (0.85, 0.05, 0.05, 1.0)
TARGET_RADIUS = 0.05  # m
TARGET_HEIGHT = 0.20  # m


def add_target(spec: mujoco.MjSpec, name: str = "target", xy: tuple[float, float] = (0.0, 1.0),
               radius: float = TARGET_RADIUS, height: float = TARGET_HEIGHT,
               rgba: tuple[float, float, float, float] = RED, solid: bool = False) -> str:
    """A red cylinder standing on the floor; a mocap body so scripts can move it.

    With ``solid`` robots bump into it (a moving target they catch up with); otherwise
    they pass through (a fixed target, whose run ends once it is reached).
    """
    body = spec.worldbody.add_body(name=name, pos=[xy[0], xy[1], 0.0], mocap=True)
    body.add_geom(name=f"{name}/geom", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                  size=[radius, height / 2, 0], pos=[0, 0, height / 2 + 0.002 * solid],
                  rgba=list(rgba), contype=int(solid), conaffinity=int(solid))
    return name
