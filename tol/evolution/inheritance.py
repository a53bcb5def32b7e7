"""The inherited brain: a child starts from its parents' learned weights.

Weights are matched by what the brain says each belongs to (its ``param_keys``), which
for the CPG is the joints' place in the frame of reference, not their module ids: an
oscillator weight goes to the child's joint at the same grid cell (x, y, z), a coupling
weight to the child's pair of joints at the same two cells. The first parent
(whose body the child mostly has) is asked first, then the second. Weights nobody
has (new joints, new neighbours) are drawn uniformly from the unit cube.

The inherited vector enters infancy as the learner's first sample: the opening point of
BO's initial design (the Latin hypercube fills the rest) or a member of the EA's first
population, so learning starts from it and adjusts it. ``inherit = false`` in an
experiment (the Darwinian setting) learns from scratch.
"""

from __future__ import annotations

from collections.abc import Hashable

import networkx as nx
import numpy as np

from tol.body.layout import Body, build_body
from tol.brain.brains import Brain


def brain_map(body: Body, weights: np.ndarray, brain: Brain) -> dict[Hashable, float]:
    """A body's learned weights keyed by what they belong to (the CPG: ("osc", cell) and
    ("pair", cell, cell))."""
    keys = brain.param_keys(body)
    w = np.asarray(weights, dtype=float)
    if len(w) != len(keys):
        raise ValueError(f"{len(w)} weights for a brain of {len(keys)}")
    return {k: float(v) for k, v in zip(keys, w, strict=True)}


def inherit(child: nx.DiGraph | Body,
            parents: list[tuple[nx.DiGraph | Body, np.ndarray | None]],
            rng: np.random.Generator, brain: Brain) -> tuple[np.ndarray, int]:
    """The child's starting weights and how many of them came from a parent."""
    body = child if isinstance(child, Body) else build_body(child)
    maps = []
    for p, w in parents:
        if w is None:
            continue
        pbody = p if isinstance(p, Body) else build_body(p)
        maps.append(brain_map(pbody, w, brain))
    keys = brain.param_keys(body)
    out = rng.random(len(keys))
    found = 0
    for k, key in enumerate(keys):
        for m in maps:
            if key in m:
                out[k] = m[key]
                found += 1
                break
    return out, found
