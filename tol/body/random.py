"""Random buildable genomes: for initial populations and property-based tests.

A genome grows from its core one module at a time, each at a random free slot; a
module that would break a rule (a taken grid cell, parts that overlap in space) is not
added, so every genome returned validates and builds.
"""

from __future__ import annotations

import networkx as nx
import numpy as np

from tol.body.layout import build_body
from tol.genome.checks import GenomeError
from tol.genome.graph import add_module, new_genome
from tol.genome.random import Weights, free_slots, random_module


def buildable(g: nx.DiGraph, max_modules: int | None = None) -> bool:
    """Whether a genome validates and its body can be built."""
    try:
        if max_modules is not None and g.number_of_nodes() > max_modules:
            return False
        build_body(g)
    except GenomeError:
        return False
    return True


def grow(g: nx.DiGraph, rng: np.random.Generator, n_new: int, weights: Weights = None,
         prefix: str = "m", max_modules: int | None = None, attempts: int = 200) -> nx.DiGraph:
    """Add up to ``n_new`` random modules to a copy of ``g``, keeping it buildable."""
    g = g.copy()
    taken = set(g.nodes)
    counter = 0
    added = 0
    for _ in range(attempts):
        if added >= n_new:
            break
        slots = free_slots(g)
        if not slots:
            break
        parent, slot = slots[int(rng.integers(len(slots)))]
        kind, orientation = random_module(rng, weights)
        while f"{prefix}{counter}" in taken:
            counter += 1
        node = f"{prefix}{counter}"
        add_module(g, parent, slot, node, kind, orientation)
        if buildable(g, max_modules):
            taken.add(node)
            added += 1
        else:
            g.remove_node(node)
    return g


def random_genome(rng: np.random.Generator, n_modules: int | tuple[int, int] = (6, 16),
                  weights: Weights = None, name: str = "random") -> nx.DiGraph:
    """A random buildable genome with about ``n_modules`` modules (a size or a range)."""
    if isinstance(n_modules, tuple):
        lo, hi = n_modules
        n_modules = int(rng.integers(lo, hi + 1))
    g = new_genome(name=name)
    return grow(g, rng, max(0, n_modules - 1), weights)
