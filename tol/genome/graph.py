"""Building genomes by hand: a thin layer over ``networkx.DiGraph``.

The graph itself is the genome; these helpers only fix the attribute names so that
code building bodies, crossover and mutation agree on them.
"""

from __future__ import annotations

from collections import Counter
from typing import Any

import networkx as nx

from tol.genome.modules import CORE, DEFAULT_CAMERA_SLOT, KINDS, ModuleKind


def new_genome(name: str = "robot", core_id: str = "core",
               camera_slot: int = DEFAULT_CAMERA_SLOT) -> nx.DiGraph:
    """A genome holding only its core; ``camera_slot`` is the face the camera looks out of."""
    g = nx.DiGraph(name=name)
    g.add_node(core_id, type=CORE.name, orientation=0, camera_slot=camera_slot)
    return g


def add_module(g: nx.DiGraph, parent: str, slot: int, node_id: str, type: str,
               orientation: int = 0, **meta) -> str:
    """Attach a new module to ``parent`` at ``slot``; returns the new node id."""
    if node_id in g:
        raise ValueError(f"module id {node_id!r} is already in the genome")
    g.add_node(node_id, type=type, orientation=orientation, **meta)
    g.add_edge(parent, node_id, slot=slot)
    return node_id


def root_of(g: nx.DiGraph) -> str:
    """The core's node id (the genome's root)."""
    for n, data in g.nodes(data=True):
        if data.get("type") == CORE.name:
            return n
    raise ValueError("genome has no core")


def module_stats(g: nx.DiGraph) -> dict[str, Any]:
    """Body statistics: modules, hinges (modules with a joint), bricks (passive modules
    besides the core), limbs (subtrees on the core) and ``counts``, modules per kind."""
    kinds = [KINDS[d["type"]] for _, d in g.nodes(data=True)]
    counts = Counter(k.name for k in kinds)
    return {"modules": len(kinds), "hinges": sum(k.joint is not None for k in kinds),
            "bricks": sum(k.passive for k in kinds), "limbs": g.out_degree(root_of(g)),
            "counts": {name: counts[name] for name in KINDS if counts[name]}}


def kind_of(g: nx.DiGraph, node: str) -> ModuleKind:
    """What kind of module ``node`` is, for a genome whose types are known (validated)."""
    return KINDS[g.nodes[node]["type"]]


def children_by_slot(g: nx.DiGraph, node: str) -> dict[int, str]:
    """The children of ``node`` keyed by the parent's slot they hang from."""
    return {g.edges[node, c]["slot"]: c for c in g.successors(node)}
