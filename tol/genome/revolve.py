"""Import Revolve robot YAML files as genomes.

Revolve's body is a tree of parts with ``id``, ``type``, optional ``orientation``
(degrees), ``children`` keyed by the parent's slot and, optionally, ``slot``: the
child's own slot that faces its parent. A module hanging from a slot other than its
back is the same module turned about the vertical, so its children's slots are renamed
to the ones seen from its parent; a kind whose ends differ (a hinge hanging from its
servo side) is kept as ``reversed`` as well; which slots each kind may hang from is
in :data:`tol.genome.modules.KINDS`. Colours (``params``) are kept as metadata; the
brain is ignored.
"""

from __future__ import annotations

import math
from typing import Any

import networkx as nx
import numpy as np
import yaml

from tol.genome.checks import GenomeError, validate
from tol.genome.lattice import SLOT_DIRECTION
from tol.genome.modules import BACK_SLOT, CORE, SLOTS, revolve_types


def genome_from_revolve_text(text: str, name: str = "robot") -> nx.DiGraph:
    """Parse a Revolve YAML document (safely) and return a validated genome."""
    try:
        doc = yaml.safe_load(text)
        return genome_from_revolve(doc, name=name)
    except yaml.YAMLError as e:
        where = getattr(e, "problem_mark", None)
        line = f" at line {where.line + 1}" if where is not None else ""
        raise GenomeError(f"not valid YAML{line}") from None
    except RecursionError:  # the depth limit of parsing and walking: far past any body size
        raise GenomeError("the Revolve body nests too deeply to be built") from None


def genome_from_revolve(doc: Any, name: str = "robot") -> nx.DiGraph:
    """Convert a parsed Revolve robot (a dict with ``body``) into a validated genome."""
    if not isinstance(doc, dict):
        raise GenomeError("a Revolve robot file must hold a mapping with a 'body'")
    body = doc.get("body", doc if "type" in doc else None)
    if not isinstance(body, dict):
        raise GenomeError("a Revolve robot file needs a 'body' mapping")
    g = nx.DiGraph(name=name)
    if isinstance(doc.get("id"), str | int):
        g.graph["revolve_id"] = str(doc["id"])
    _add_part(g, body, parent=None, parent_slot=None, path="body")
    return validate(g)


def _add_part(g: nx.DiGraph, part: Any, parent: str | None, parent_slot: int | None,
              path: str) -> None:
    if not isinstance(part, dict):
        raise GenomeError(f"{path}: a body part must be a mapping")
    if "id" not in part or not isinstance(part["id"], str | int) or isinstance(part["id"], bool):
        raise GenomeError(f"{path}: a body part needs an 'id'")
    node = str(part["id"])
    if node in g:
        raise GenomeError(f"module {node!r}: id used twice")
    rtype = part.get("type")
    types = revolve_types()
    if rtype not in types:
        raise GenomeError(f"module {node!r}: Revolve type {rtype!r} is not supported "
                          f"(supported: {', '.join(types)})")
    kind = types[rtype]
    orientation = _orientation(node, part.get("orientation", 0))
    attrs: dict[str, Any] = {"type": kind.name, "orientation": orientation}
    color = _color(part.get("params"))
    if color is not None:
        attrs["color"] = color

    own_slot = _slot(node, part.get("slot", 0), "its own 'slot'")
    if parent is None:
        if kind is not CORE:
            raise GenomeError(f"module {node!r}: the root of a Revolve body must be a core, "
                              f"not {rtype}")
        if "slot" in part:
            raise GenomeError(f"module {node!r}: the core hangs from nothing, "
                              "so it cannot have a 'slot'")
        rename = {s: s for s in kind.child_slots}
    elif not kind.attach_slots:
        raise GenomeError(f"module {node!r}: a {kind.name} cannot hang from another module")
    elif own_slot not in kind.attach_slots:
        raise GenomeError(f"module {node!r}: a {kind.name} attaches by slot "
                          f"{' or '.join(map(str, kind.attach_slots))}, not {own_slot}")
    else:
        rename = {s: seen for s, seen in _turned(own_slot).items() if seen in kind.child_slots}
        if kind.reversible and own_slot != BACK_SLOT:
            attrs["reversed"] = True
    g.add_node(node, **attrs)
    if parent is not None:
        g.add_edge(parent, node, slot=parent_slot)

    children = part.get("children") or {}
    if not isinstance(children, dict):
        raise GenomeError(f"module {node!r}: 'children' must be a mapping of slot to part")
    for key, child in children.items():
        slot = _slot(node, key, "a child slot")
        if slot not in rename:
            free = ", ".join(str(k) for k in sorted(rename))
            raise GenomeError(f"module {node!r}: a child at slot {slot} is not possible "
                              f"for {rtype} attached by slot {own_slot} (free: {free})")
        _add_part(g, child, node, rename[slot], f"{path}.children.{slot}")


def _turned(own_slot: int) -> dict[int, int]:
    """Each other slot of a module hanging from ``own_slot``, as seen from its parent.

    Hanging from another face is hanging from the back after a turn about the vertical:
    the one that takes the direction of ``own_slot`` to the back's.
    """
    a, b = SLOT_DIRECTION[own_slot][:2], SLOT_DIRECTION[BACK_SLOT][:2]
    cos, sin = a @ b, a[0] * b[1] - a[1] * b[0]
    turn = np.array([[cos, -sin], [sin, cos]])
    slot_at = {tuple(d[:2].tolist()): s for s, d in SLOT_DIRECTION.items()}
    return {s: slot_at[tuple((turn @ d[:2]).tolist())]
            for s, d in SLOT_DIRECTION.items() if s != own_slot}


def _slot(node: str, value: Any, what: str) -> int:
    if isinstance(value, bool):
        raise GenomeError(f"module {node!r}: {what} {value!r} is not a slot number")
    try:
        slot = int(str(value).strip())
    except ValueError:
        raise GenomeError(f"module {node!r}: {what} {value!r} is not a slot number") from None
    if slot not in SLOTS:
        raise GenomeError(f"module {node!r}: {what} {slot} is not a slot 0-3")
    return slot


def _orientation(node: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise GenomeError(f"module {node!r}: orientation {value!r} is not a number of degrees")
    if value != round(value) or round(value) % 90:
        raise GenomeError(f"module {node!r}: orientation {value!r} is not a multiple "
                          "of 90 degrees")
    return round(value) % 360


def _color(params: Any) -> list[float] | None:
    if not isinstance(params, dict):
        return None
    try:
        rgb = [float(params[k]) for k in ("red", "green", "blue")]
    except (KeyError, TypeError, ValueError):
        return None
    return rgb if all(0.0 <= c <= 1.0 for c in rgb) else None
