"""Body traits: a body's shape as a few numbers, and how much a population's bodies differ.

Evolution is judged on bodies as well as fitness (did the population keep trying shapes,
or settle on one?); a stored genome is enough to answer, no simulation needed.
"""

from __future__ import annotations

from itertools import combinations
from typing import Any

import numpy as np

from tol.genome.graph import module_stats
from tol.genome.io import genome_from_dict
from tol.genome.lattice import lattice


def descriptor(graph: dict[str, Any]) -> np.ndarray:
    """A body's shape in numbers: modules, hinges, bricks, limbs, width, length, height."""
    g = genome_from_dict(graph)
    cells = np.array([c.pos for c in lattice(g).values()])
    extent = cells.max(axis=0) - cells.min(axis=0) + 1
    s = module_stats(g)
    return np.array([s["modules"], s["hinges"], s["bricks"], s["limbs"], *extent], dtype=float)


def size(graph: dict[str, Any]) -> dict[str, float]:
    """A body's size at rest in metres: ``extent``, the larger side of the ground it
    covers, and ``height``, from its lowest to its highest part."""
    from tol.body.layout import build_body

    body = build_body(genome_from_dict(graph))
    low = np.min([b.center - b.extents() for b in body.boxes], axis=0)
    high = np.max([b.center + b.extents() for b in body.boxes], axis=0)
    span = high - low
    return {"extent": float(max(span[0], span[1])), "height": float(span[2])}


def diversity(graphs: list[dict[str, Any]]) -> float:
    """Mean pairwise L1 distance between body descriptors (0 when all bodies match)."""
    if len(graphs) < 2:
        return 0.0
    d = [descriptor(g) for g in graphs]
    return float(np.mean([np.abs(a - b).sum() for a, b in combinations(d, 2)]))
