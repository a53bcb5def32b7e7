"""Module kinds and their attachment rules (the genetic alphabet), described once.

Slots follow Revolve: 0 = back, 1 = front, 2 = left, 3 = right, seen from the module
looking away from its parent. A module hangs from its own back slot, so its children
attach at the others it has; the core hangs from nothing and has all four. Every stage
that checks, grows, places, simulates, imports or counts modules reads :data:`KINDS`
rather than asking which kind a module is, so a rule changes here or nowhere.

:data:`KINDS` is the registry of kinds (a :class:`tol.core.registry.Registry`, like the
learners', tasks' and terrains'). A new kind is one :class:`ModuleKind` given to
:func:`register_kind` (its parts' sizes and masses with it, where the hardware does not
know them), or named ``module:NAME`` in a file (:mod:`tol.genome.kinds`): validation,
random genomes, mutation, bodies, models and the stored counts take it from there.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any

from tol.core.errors import InputError
from tol.core.registry import Registry

BACK_SLOT, FRONT_SLOT, LEFT_SLOT, RIGHT_SLOT = 0, 1, 2, 3
SLOTS = (BACK_SLOT, FRONT_SLOT, LEFT_SLOT, RIGHT_SLOT)

ORIENTATIONS = (0, 90, 180, 270)  # degrees about the attachment axis
KIND_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_-]*")  # a kind's or part's name: no path, no NUL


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
    grow_weight: float = 0.0  # its share of the modules random growth and mutation add
    revolve: tuple[str, ...] = ()  # its ``type`` names in Revolve robot files
    # parts the hardware does not know: (name, (forward, left, up) size in m, mass in kg)
    new_parts: tuple[tuple[str, tuple[float, float, float], float], ...] = ()

    @property
    def passive(self) -> bool:
        """A module without a joint that hangs from another (a brick, say)."""
        return self.joint is None and bool(self.attach_slots)


CORE = ModuleKind("core", parts=("core",), child_slots=SLOTS, attach_slots=(),
                  orientations=(0,), grown_orientations=(0,), camera=True,
                  revolve=("Core", "CoreComponent"))
BRICK = ModuleKind("brick", parts=("brick",), child_slots=(FRONT_SLOT, LEFT_SLOT, RIGHT_SLOT),
                   attach_slots=SLOTS, orientations=ORIENTATIONS,
                   grown_orientations=ORIENTATIONS, swap="hinge", grow_weight=0.5,
                   revolve=("FixedBrick",))
# A hinge turned by 0 lifts its limb, by 90 swings it: new hinges get one or the other.
HINGE = ModuleKind("hinge", parts=("frame", "servo"), child_slots=(FRONT_SLOT,),
                   attach_slots=(BACK_SLOT, FRONT_SLOT), orientations=ORIENTATIONS,
                   grown_orientations=(0, 90), joint="servo", reversible=True, swap="brick",
                   grow_weight=0.5, revolve=("ActiveHinge",))


def _kind_contract(obj: Any) -> str | None:
    return None if isinstance(obj, ModuleKind) else \
        f"is a {type(obj).__name__}, not a ModuleKind"


KINDS = Registry("module kind", _kind_contract)
# Random growth draws in this order (hinge first), so that a uniform draw below the
# hinge's share is a hinge, as it always was.
for _kind in (CORE, HINGE, BRICK):
    KINDS.register(_kind.name)(_kind)
NEW_PARTS: dict[str, tuple[tuple[float, float, float], float]] = {}


def register_kind(kind: ModuleKind) -> ModuleKind:
    """Add a kind of module to the alphabet (a test's long brick, a new sensor): genomes
    may then use its name. Checked here, so a kind that cannot work is refused now; the
    same kind registered again is no change."""
    if not isinstance(kind, ModuleKind):
        raise InputError(f"module kind: {_kind_contract(kind)}")
    if kind.name in KINDS:
        if KINDS[kind.name] != kind:
            raise InputError(f"module kind {kind.name!r} is already defined differently")
        return kind
    if not isinstance(kind.name, str) or not KIND_NAME.fullmatch(kind.name):
        raise InputError(f"module kind name {kind.name!r}: letters, digits, '_' or '-', "
                         "starting with a letter")
    problems = _part_problems(kind)
    if not kind.attach_slots:
        problems.append("it must hang from a slot (only the core is the root)")
    elif kind.attach_slots[0] != BACK_SLOT:
        problems.append("its first attach slot must be the back (0)")
    if not set(kind.child_slots) <= set(SLOTS):
        problems.append(f"child slots must be among {SLOTS}")
    if not set(kind.grown_orientations) <= set(kind.orientations):
        problems.append("grown orientations must be among its orientations")
    if kind.joint is not None and kind.joint not in kind.parts:
        problems.append(f"its joint {kind.joint!r} is not one of its parts")
    if kind.swap is not None and kind.swap not in KINDS and kind.swap != kind.name:
        problems.append(f"it swaps into {kind.swap!r}, which is not a kind")
    if kind.camera:
        problems.append("only the core carries the camera")
    if not (math.isfinite(kind.grow_weight) and kind.grow_weight >= 0):
        problems.append("its grow weight must be a number from 0 on")
    if problems:
        raise InputError(f"module kind {kind.name!r}: {'; '.join(problems)}")
    for name, size, mass in kind.new_parts:
        NEW_PARTS[name] = (tuple(float(v) for v in size), float(mass))
    return KINDS.register(kind.name)(kind)


def _part_problems(kind: ModuleKind) -> list[str]:
    """What is wrong with a kind's parts: each has a name, and a size and mass (the
    hardware's, another kind's or brought here), all finite and above zero."""
    problems = []
    if not kind.parts:
        problems.append("it has no parts")
    brought = {}
    for entry in kind.new_parts:
        try:
            name, size, mass = entry
            size, mass = tuple(float(v) for v in size), float(mass)
        except (TypeError, ValueError):
            problems.append(f"new part {entry!r} is not (name, (forward, left, up), mass)")
            continue
        if len(size) != 3 or not all(math.isfinite(v) and v > 0 for v in size):
            problems.append(f"part {name!r}: its size must be three lengths above 0 m, "
                            f"got {size}")
        if not (math.isfinite(mass) and mass > 0):
            problems.append(f"part {name!r}: its mass must be above 0 kg, got {mass}")
        brought[name] = size
    known = {p for k in KINDS.values() for p in k.parts} | set(NEW_PARTS) | set(brought)
    for part in kind.parts:
        if not isinstance(part, str) or not KIND_NAME.fullmatch(part):
            problems.append(f"part name {part!r}: letters, digits, '_' or '-'")
        elif part not in known:
            problems.append(f"part {part!r} has no size or mass (give it in new_parts)")
    return problems


def grown_kinds(weights: dict[str, float] | None = None) -> list[ModuleKind]:
    """The kinds growth and mutation add: those with a share above 0 (``grow_weight``,
    or ``weights`` where it names the kind)."""
    return [k for k in KINDS.values() if (weights or {}).get(k.name, k.grow_weight) > 0]


def revolve_types() -> dict[str, ModuleKind]:
    """Revolve's ``type`` names and the kinds they mean."""
    return {name: k for k in KINDS.values() for name in k.revolve}

DEFAULT_CAMERA_SLOT = FRONT_SLOT
DEFAULT_MAX_MODULES = 40
