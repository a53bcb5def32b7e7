"""The inherited brain: a child starts from its parents' learned CPG weights.

Weights are matched by the joints' place in the frame of reference, not by module ids:
an oscillator weight goes to the child's joint at the same grid cell (x, y, z), a
coupling weight to the child's pair of joints at the same two cells. The first parent
(whose body the child mostly has) is asked first, then the second. Weights nobody
has (new joints, new neighbours) are drawn uniformly from the unit cube.

The inherited vector enters infancy as the learner's first sample: the opening point of
BO's initial design (the Latin hypercube fills the rest) or a member of the EA's first
population, so learning starts from it and adjusts it. ``inherit = false`` in an
experiment (the Darwinian setting) learns from scratch.
"""

from __future__ import annotations

import networkx as nx
import numpy as np

from tol.body.frame import couplings
from tol.body.layout import Body, build_body

Cell = tuple[int, int, int]


def brain_map(body: Body, weights: np.ndarray) -> dict[tuple, float]:
    """A body's learned weights keyed by place: ("osc", cell) and ("pair", cell, cell)."""
    cells = [j.grid for j in body.joints]
    pairs = couplings(body)
    w = np.asarray(weights, dtype=float)
    if len(w) != len(cells) + len(pairs):
        raise ValueError(f"{len(w)} weights for a brain of {len(cells) + len(pairs)}")
    out: dict[tuple, float] = {("osc", c): float(w[i]) for i, c in enumerate(cells)}
    for k, (i, j) in enumerate(pairs):
        out[("pair", *sorted((cells[i], cells[j])))] = float(w[len(cells) + k])
    return out


def inherit(child: nx.DiGraph | Body,
            parents: list[tuple[nx.DiGraph | Body, np.ndarray | None]],
            rng: np.random.Generator) -> tuple[np.ndarray, int]:
    """The child's starting weights and how many of them came from a parent."""
    body = child if isinstance(child, Body) else build_body(child)
    maps = []
    for p, w in parents:
        if w is None:
            continue
        pbody = p if isinstance(p, Body) else build_body(p)
        maps.append(brain_map(pbody, w))
    cells = [j.grid for j in body.joints]
    keys = [("osc", c) for c in cells] + [("pair", *sorted((cells[i], cells[j])))
                                          for i, j in couplings(body)]
    out = rng.random(len(keys))
    found = 0
    for k, key in enumerate(keys):
        for m in maps:
            if key in m:
                out[k] = m[key]
                found += 1
                break
    return out, found
