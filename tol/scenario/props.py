"""What the scenarios put in the world: targets, a wheeled robot, scripted paths."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import mujoco

from tol.sim.world import RED, TARGET_HEIGHT, TARGET_RADIUS

GREY = (0.55, 0.55, 0.58, 1.0)
BLACK = (0.08, 0.08, 0.08, 1.0)

Path = Callable[[float], tuple[float, float]]


def add_wheeled_robot(spec: mujoco.MjSpec, name: str = "robobo",
                      xy: tuple[float, float] = (0.0, 0.35)) -> str:
    """A Robobo-like wheeled robot (a mocap body: it follows its script exactly) with the
    red target cylinder mounted at its back, facing the follower.

    The body origin is the cylinder's axis, so the scripted path is the target's path.
    It collides: a follower that catches up bumps into it (and is pushed), as on the floor
    of the lab, instead of walking through it.
    """
    body = spec.worldbody.add_body(name=name, pos=[xy[0], xy[1], 0.0], mocap=True)
    body.add_geom(name=f"{name}/target", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                  size=[TARGET_RADIUS, TARGET_HEIGHT / 2, 0],
                  pos=[0, 0, TARGET_HEIGHT / 2 + 0.002], rgba=list(RED))
    base = [0.0, TARGET_RADIUS + 0.09, 0.045]
    body.add_geom(name=f"{name}/base", type=mujoco.mjtGeom.mjGEOM_BOX,
                  size=[0.065, 0.09, 0.03], pos=base, rgba=list(GREY))
    for i, (dx, dy) in enumerate([(-1, -1), (-1, 1), (1, -1), (1, 1)]):
        body.add_geom(name=f"{name}/wheel{i}", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                      size=[0.03, 0.008, 0], pos=[dx * 0.073, base[1] + dy * 0.055, 0.03],
                      quat=[math.cos(math.pi / 4), 0, math.sin(math.pi / 4), 0],
                      rgba=list(BLACK), contype=0, conaffinity=0)
    return name


def s_curve(start: tuple[float, float], speed: float, turn_at: float,
            angle_deg: float = 45.0) -> Path:
    """Drive ``angle_deg`` to the right of North, then as far to the left, turning at
    ``turn_at`` seconds (the paper's Robobo: right, then left)."""
    a = math.radians(angle_deg)
    right = (math.sin(a), math.cos(a))
    left = (-math.sin(a), math.cos(a))

    def path(t: float) -> tuple[float, float]:
        t1 = min(t, turn_at)
        t2 = max(t - turn_at, 0.0)
        return (start[0] + speed * (t1 * right[0] + t2 * left[0]),
                start[1] + speed * (t1 * right[1] + t2 * left[1]))

    return path


def standing(xy: tuple[float, float]) -> Path:
    return lambda t: xy


@dataclass(frozen=True)
class FixedTarget:
    side: str  # left, ahead, right
    angle_deg: float  # bearing from the robot's start, negative on the left
    distance: float

    @property
    def xy(self) -> tuple[float, float]:
        a = math.radians(self.angle_deg)
        return (self.distance * math.sin(a), self.distance * math.cos(a))
