"""Random choices of the genetic alphabet: where a module may attach, which kind a new one
is (by the kinds' grow weights). Random *buildable* genomes, which need the body to be
built, are :mod:`tol.body.random`."""

from __future__ import annotations

import networkx as nx
import numpy as np

from tol.genome.graph import kind_of
from tol.genome.modules import ModuleKind, grown_kinds


def free_slots(g: nx.DiGraph) -> list[tuple[str, int]]:
    """Every (module, slot) where a child could attach, in a stable order."""
    out = []
    for n in g.nodes:
        used = {g.edges[n, c]["slot"] for c in g.successors(n)}
        out.extend((n, s) for s in kind_of(g, n).child_slots if s not in used)
    return out


Weights = dict[str, float] | None  # kind -> share of grown modules; None: the kinds' own


def pick_kind(rng: np.random.Generator, kinds: list[ModuleKind],
              weights: Weights = None) -> ModuleKind:
    """One of ``kinds`` with probability proportional to its grow weight (``weights``
    overrides the kinds' own), by one uniform draw; none when there is a single kind."""
    w = [(weights or {}).get(k.name, k.grow_weight) for k in kinds]
    chosen = [(k, x) for k, x in zip(kinds, w, strict=True) if x > 0]
    if len(chosen) == 1:
        return chosen[0][0]
    total = sum(x for _, x in chosen)
    u, acc = rng.random(), 0.0
    for kind, x in chosen:
        acc += x / total
        if u < acc:
            return kind
    return chosen[-1][0]


def random_module(rng: np.random.Generator, weights: Weights = None) -> tuple[str, int]:
    """A random module type (by grow weights) and one of the orientations its kind is
    grown with."""
    kind = pick_kind(rng, grown_kinds(weights), weights)
    return kind.name, int(rng.choice(kind.grown_orientations))
