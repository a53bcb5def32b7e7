"""Module kinds and their attachment rules (the genetic alphabet), described once.

Slots follow Revolve: 0 = back, 1 = front, 2 = left, 3 = right, seen from the module
looking away from its parent. A module hangs from its own back slot, so its children
attach at the others it has; the core hangs from nothing and has all four. Every stage
that checks, grows, places or simulates modules reads :data:`KINDS` rather than asking
which kind a module is, so a rule changes here or nowhere.
"""

from __future__ import annotations

from dataclasses import dataclass

BACK_SLOT, FRONT_SLOT, LEFT_SLOT, RIGHT_SLOT = 0, 1, 2, 3
SLOTS = (BACK_SLOT, FRONT_SLOT, LEFT_SLOT, RIGHT_SLOT)

ORIENTATIONS = (0, 90, 180, 270)  # degrees about the attachment axis


@dataclass(frozen=True)
class ModuleKind:
    """One kind of module: its slots, its parts and what it carries.

    A genome hangs every module from its back slot; the other ``attach_slots`` occur only
    in Revolve files, which the importer turns into the back (see :mod:`tol.genome.revolve`).
    """

    name: str  # the genome's ``type``
    parts: tuple[str, ...]  # boxes from the parent outwards; Hardware has each one's size, mass
    child_slots: tuple[int, ...]  # own slots children hang from
    attach_slots: tuple[int, ...]  # own slots it may hang from, back first; none: the root
    orientations: tuple[int, ...]  # the turns it may have
    grown_orientations: tuple[int, ...]  # the turns a newly grown one gets
    joint: str | None = None  # the part holding its servo's axis; the parts after the first move
    camera: bool = False  # looks out of one of its child slots (its ``camera_slot``)
    reversible: bool = False  # its ends differ: hung from its front it is ``reversed``, not turned
    swap: str | None = None  # the kind the swap mutation turns it into


CORE = ModuleKind("core", parts=("core",), child_slots=SLOTS, attach_slots=(),
                  orientations=(0,), grown_orientations=(0,), camera=True)
BRICK = ModuleKind("brick", parts=("brick",), child_slots=(FRONT_SLOT, LEFT_SLOT, RIGHT_SLOT),
                   attach_slots=SLOTS, orientations=ORIENTATIONS,
                   grown_orientations=ORIENTATIONS, swap="hinge")
# A hinge turned by 0 lifts its limb, by 90 swings it: new hinges get one or the other.
HINGE = ModuleKind("hinge", parts=("frame", "servo"), child_slots=(FRONT_SLOT,),
                   attach_slots=(BACK_SLOT, FRONT_SLOT), orientations=ORIENTATIONS,
                   grown_orientations=(0, 90), joint="servo", reversible=True, swap="brick")
KINDS = {kind.name: kind for kind in (CORE, BRICK, HINGE)}

DEFAULT_CAMERA_SLOT = FRONT_SLOT
DEFAULT_MAX_MODULES = 40
