"""Physical constants of the modules (RoboGen hardware, as used by Revolve).

One frozen dataclass so that an experiment can change the hardware in one place
(for example Revolve2's wider joint range) and so that every number has a name.
Sizes are full box extents in metres along (forward, left, up) of the module. Each part
a module kind is made of (:attr:`tol.genome.modules.ModuleKind.parts`) has a
``<part>_size`` and a ``<part>_mass``, found by :meth:`Hardware.part`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from tol.genome.modules import NEW_PARTS


@dataclass(frozen=True)
class Hardware:
    """Module sizes, masses and the servo model."""

    core_size: tuple[float, float, float] = (0.089, 0.089, 0.045)
    core_mass: float = 0.090
    # The brick's slot plates sit 0.019 m from its centre; their 1.5 mm thickness is
    # folded into the box, so neighbours meet at its faces (0.0205 m from the centre).
    brick_size: tuple[float, float, float] = (0.041, 0.041, 0.0355)
    brick_mass: float = 0.0102
    frame_size: tuple[float, float, float] = (0.022, 0.03575, 0.010)
    frame_mass: float = 0.0017
    servo_size: tuple[float, float, float] = (0.0245, 0.02575, 0.015)
    servo_mass: float = 0.009
    # The joint axis lies across the limb, this far from the servo's centre towards the frame.
    joint_offset: float = 0.0085
    joint_range: float = math.pi / 4  # +-45 degrees
    servo_effort: float = 0.17658  # N m
    servo_velocity: float = 5.236  # rad/s, the servo's no-load speed
    servo_kp: float = 5.0  # N m / rad, Revolve2's position gain
    joint_armature: float = 0.002  # kg m^2, the gearbox's reflected rotor inertia
    friction: float = 1.0

    def part(self, name: str) -> tuple[tuple[float, float, float], float]:
        """Size and mass of a part by the name its module kind gives it: the hardware's,
        or those a registered kind brought (:func:`tol.genome.modules.register_kind`)."""
        if hasattr(self, f"{name}_size"):
            return getattr(self, f"{name}_size"), getattr(self, f"{name}_mass")
        return NEW_PARTS[name]

    @property
    def joint_damping(self) -> float:
        """Damping that makes the servo's speed-torque line a DC motor's.

        With full effort the joint then settles at exactly ``servo_velocity``: net torque
        is ``effort - damping * speed``. (Revolve2 uses 0.05; this gives 0.0337.)
        """
        return self.servo_effort / self.servo_velocity


HARDWARE = Hardware()
