"""Genome validation: every rule names the module that breaks it.

A body that cannot be built is refused, never silently repaired: the first broken
rule is raised as :class:`GenomeError` with the offending node and the rule.
"""

from __future__ import annotations

import networkx as nx

from tol.core.errors import InputError
from tol.core.text import MAX_NAME, check_text
from tol.genome.graph import kind_of
from tol.genome.lattice import lattice
from tol.genome.modules import CORE, DEFAULT_CAMERA_SLOT, DEFAULT_MAX_MODULES, KINDS, ORIENTATIONS


class GenomeError(InputError):
    """A genome breaks a rule; the message names the module and the rule."""


def validate(g: nx.DiGraph, max_modules: int = DEFAULT_MAX_MODULES) -> nx.DiGraph:
    """Check every rule of a buildable genome; returns ``g`` unchanged when it holds."""
    if not isinstance(g, nx.DiGraph):
        raise GenomeError("a genome must be a networkx.DiGraph")
    if g.number_of_nodes() == 0:
        raise GenomeError("genome is empty: it needs a core")
    if g.number_of_nodes() > max_modules:
        raise GenomeError(
            f"genome has {g.number_of_nodes()} modules, more than the maximum of {max_modules}"
        )
    _check_ids(g)
    _check_modules(g)
    root = _check_core(g)
    _check_tree(g, root)
    _check_slots(g)
    _check_cells(g)
    return g


def _check_ids(g: nx.DiGraph) -> None:
    """Ids and the genome's name are text every later stage can hold (MuJoCo's names,
    the database, file names, messages)."""
    try:
        check_text(g.graph.get("name", "robot"), "the genome's name", longest=MAX_NAME)
        for n in g.nodes:
            check_text(n, "a module id")
    except InputError as e:
        raise GenomeError(str(e)) from None


def _check_modules(g: nx.DiGraph) -> None:
    for n, data in g.nodes(data=True):
        name = data.get("type")
        kind = KINDS.get(name) if isinstance(name, str) else None
        if kind is None:
            raise GenomeError(
                f"module {n!r}: unknown type {name!r} (expected one of {', '.join(KINDS)})"
            )
        orientation = data.get("orientation", 0)
        if (not isinstance(orientation, int) or isinstance(orientation, bool)
                or orientation not in ORIENTATIONS):
            raise GenomeError(
                f"module {n!r}: orientation {orientation!r} is not one of "
                f"{', '.join(map(str, ORIENTATIONS))} degrees"
            )
        if orientation not in kind.orientations:
            raise GenomeError(f"module {n!r}: a {kind.name}'s orientation must be "
                              f"{' or '.join(map(str, kind.orientations))}")
        color = data.get("color")
        if color is not None and not _is_color(color):
            raise GenomeError(f"module {n!r}: color {color!r} is not three numbers from 0 to 1 "
                              "(red, green, blue)")
        camera = data.get("camera_slot", DEFAULT_CAMERA_SLOT)
        if kind.camera and (type(camera) is not int or camera not in kind.child_slots):
            raise GenomeError(f"module {n!r}: camera_slot {camera!r} is not a slot "
                              f"{kind.child_slots[0]}-{kind.child_slots[-1]}")


def _is_color(value: object) -> bool:
    return (isinstance(value, list | tuple) and len(value) == 3
            and all(isinstance(v, int | float) and not isinstance(v, bool)
                    and 0.0 <= v <= 1.0 for v in value))


def _check_core(g: nx.DiGraph) -> str:
    cores = [n for n in g if kind_of(g, n) is CORE]
    if not cores:
        raise GenomeError("genome has no core")
    if len(cores) > 1:
        raise GenomeError(f"genome has {len(cores)} cores ({', '.join(map(repr, cores))}); "
                          "exactly one is allowed")
    root = cores[0]
    parents = list(g.predecessors(root))
    if parents:
        raise GenomeError(f"module {root!r}: the core must be the root, but it hangs from "
                          f"{parents[0]!r}")
    return root


def _check_tree(g: nx.DiGraph, root: str) -> None:
    for n in g.nodes:
        parents = list(g.predecessors(n))
        if len(parents) > 1:
            raise GenomeError(f"module {n!r} has {len(parents)} parents "
                              f"({', '.join(map(repr, parents))}); a body is a tree")
    reachable = nx.descendants(g, root) | {root}
    for n in g.nodes:
        if n in reachable:
            continue
        seen = [n]
        while True:
            parents = list(g.predecessors(seen[-1]))
            if not parents:
                raise GenomeError(f"module {n!r} is not connected to the core")
            if parents[0] in seen:
                loop = seen[seen.index(parents[0]):]
                cycle = " -> ".join(map(repr, [*reversed(loop), loop[-1]]))
                raise GenomeError(f"modules form a cycle ({cycle}); a body is a tree")
            seen.append(parents[0])


def _check_slots(g: nx.DiGraph) -> None:
    for n in g.nodes:
        kind = kind_of(g, n)
        used: dict[int, str] = {}
        for child in g.successors(n):
            slot = g.edges[n, child].get("slot")
            valid = kind.child_slots
            if not isinstance(slot, int) or isinstance(slot, bool) or slot not in valid:
                raise GenomeError(
                    f"module {child!r}: slot {slot!r} is not a child slot of {kind.name} {n!r} "
                    f"(valid: {', '.join(map(str, valid))})"
                )
            if slot in used:
                raise GenomeError(f"module {n!r}: slot {slot} is used by both "
                                  f"{used[slot]!r} and {child!r}")
            used[slot] = child


def _check_cells(g: nx.DiGraph) -> None:
    taken: dict[tuple[int, int, int], str] = {}
    for n, cell in lattice(g).items():
        if cell.pos in taken:
            raise GenomeError(f"modules {taken[cell.pos]!r} and {n!r} occupy the same grid "
                              f"cell {cell.pos}")
        taken[cell.pos] = n
