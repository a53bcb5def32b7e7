"""Import Revolve robot YAML files as genomes.

Revolve's body is a tree of parts with ``id``, ``type``, optional ``orientation``
(degrees), ``children`` keyed by the parent's slot and, optionally, ``slot``: the
child's own slot that faces its parent. A brick hanging from a slot other than 0 is
the same square brick turned about the vertical, so its children's slots are renamed
to the ones seen from its parent; a hinge hanging from its slot 1 (servo side) is kept
as a ``reversed`` hinge. Colours (``params``) are kept as metadata; the brain is ignored.
"""

from __future__ import annotations

import math
from typing import Any

import networkx as nx
import yaml

from tol.genome.modules import BRICK, CORE, HINGE
from tol.genome.validate import GenomeError, validate

REVOLVE_TYPES = {
    "Core": CORE,
    "CoreComponent": CORE,
    "FixedBrick": BRICK,
    "ActiveHinge": HINGE,
}

# For a brick hanging from its own slot k: brick slot j -> slot seen from the parent.
_BRICK_RENAME = {
    0: {1: 1, 2: 2, 3: 3},
    1: {0: 1, 2: 3, 3: 2},
    2: {0: 3, 1: 2, 3: 1},
    3: {0: 2, 1: 3, 2: 1},
}


def genome_from_revolve_text(text: str, name: str = "robot") -> nx.DiGraph:
    """Parse a Revolve YAML document (safely) and return a validated genome."""
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as e:
        where = getattr(e, "problem_mark", None)
        line = f" at line {where.line + 1}" if where is not None else ""
        raise GenomeError(f"not valid YAML{line}") from None
    return genome_from_revolve(doc, name=name)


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
    if rtype not in REVOLVE_TYPES:
        raise GenomeError(f"module {node!r}: Revolve type {rtype!r} is not supported "
                          f"(supported: {', '.join(REVOLVE_TYPES)})")
    kind = REVOLVE_TYPES[rtype]
    orientation = _orientation(node, part.get("orientation", 0))
    attrs: dict[str, Any] = {"type": kind, "orientation": orientation}
    color = _color(part.get("params"))
    if color is not None:
        attrs["color"] = color

    own_slot = _slot(node, part.get("slot", 0), "its own 'slot'")
    if parent is None:
        if kind != CORE:
            raise GenomeError(f"module {node!r}: the root of a Revolve body must be a core, "
                              f"not {rtype}")
        if "slot" in part:
            raise GenomeError(f"module {node!r}: the core hangs from nothing, "
                              "so it cannot have a 'slot'")
    rename = {0: 0, 1: 1, 2: 2, 3: 3}
    if kind == BRICK:
        rename = _BRICK_RENAME[own_slot]
    elif kind == HINGE:
        if own_slot not in (0, 1):
            raise GenomeError(f"module {node!r}: a hinge attaches by slot 0 or 1, "
                              f"not {own_slot}")
        if own_slot == 1:
            attrs["reversed"] = True
            rename = {0: 1}
        else:
            rename = {1: 1}
    elif parent is not None:
        raise GenomeError(f"module {node!r}: a core cannot hang from another module")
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


def _slot(node: str, value: Any, what: str) -> int:
    if isinstance(value, bool):
        raise GenomeError(f"module {node!r}: {what} {value!r} is not a slot number")
    try:
        slot = int(str(value).strip())
    except ValueError:
        raise GenomeError(f"module {node!r}: {what} {value!r} is not a slot number") from None
    if slot not in (0, 1, 2, 3):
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
