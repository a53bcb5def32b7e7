"""The terrains, found by name: tol's own declared here with the settings table each is
built with (``[world.hills]``, ...; their builders, in :mod:`tol.sim.world`, imported on
first use) and any ``module:function`` of the user's.

What each terrain is, and how a user's builder is called, is told in :mod:`tol.sim.world`;
here is what a settings tree needs to list the names and tables, so that a command's help
imports no numpy."""

from __future__ import annotations

from dataclasses import dataclass

from tol.core.registry import Builtin, Registry
from tol.core.settings import Node, setting

EXTENT = 8.0  # m, half the side of the square the terrain covers


@dataclass(frozen=True)
class Hills(Node):
    """Hills: a smooth heightfield."""

    height: float = setting(0.1, "m from the lowest valley to the highest top", positive=True,
                            high=2.0)
    scale: float = setting(1.0, "m, about the width of a hill", positive=True, high=EXTENT)


@dataclass(frozen=True)
class Rough(Node):
    """Rough ground: a random heightfield."""

    height: float = setting(0.02, "m, the largest height of a grid point", positive=True,
                            high=0.5)
    scale: float = setting(0.1, "m between grid points", low=0.02, high=EXTENT)


@dataclass(frozen=True)
class Steps(Node):
    """Steps: square tiles at random heights."""

    height: float = setting(0.02, "m, the height of one step", positive=True, high=0.5)
    width: float = setting(0.4, "m, the side of a tile", low=0.05, high=EXTENT)
    levels: int = setting(3, "the most steps a tile stands above the floor", low=1, high=20)


@dataclass(frozen=True)
class Slope(Node):
    """A slope: the floor tilted, rising towards North."""

    angle: float = setting(5.0, "degrees; negative falls towards North", low=-45.0, high=45.0)


TERRAINS = Registry("terrain", default="flat", builtins={
    "flat": "tol.sim.world:FLAT",
    **{name: Builtin(f"tol.sim.world:{name}", node, f"terrain {name!r}")
       for name, node in (("hills", Hills), ("rough", Rough), ("steps", Steps),
                          ("slope", Slope))}})


def check_terrain_name(name: str) -> None:
    TERRAINS.check(name)
