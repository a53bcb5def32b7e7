"""Making children: crossover of two genomes and mutation of one.

Crossover exchanges subtrees at compatible attachment points: a random subtree of the
second parent replaces a random subtree of the first at the same place (the first
parent's slot), so a child can be most of a gecko with one leg of a spider, as babyA
was. Mutation applies each operator with its own probability: ``add`` a limb (a hinge
and a brick) or a single module at a free slot, ``remove`` a subtree, change a hinge's
``orientation``, ``swap`` a brick for a hinge or back. A child is only born if it
validates and its body builds; a failed attempt is counted by its reason and replaced
by another attempt (see :func:`make_child`).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import Any

import networkx as nx
import numpy as np

from tol.body.layout import build_body
from tol.core.errors import InputError
from tol.core.registry import call_user
from tol.evolution.config import (
    CROSSOVERS,
    MUTATIONS,
    OPERATORS,
    GrowthConfig,
    MutationConfig,
    ReproductionConfig,
)
from tol.genome.checks import GenomeError, validate
from tol.genome.graph import children_by_slot, kind_of, root_of
from tol.genome.modules import (
    FRONT_SLOT,
    KINDS,
    ModuleKind,
    grown_kinds,
)
from tol.genome.random import free_slots, pick_kind, random_module


def _fresh(g: nx.DiGraph, stem: str = "n") -> str:
    i = g.number_of_nodes()
    while f"{stem}{i}" in g:
        i += 1
    return f"{stem}{i}"


def _hanging(g: nx.DiGraph) -> list[str]:
    """Every module that hangs from a parent (all but the core): what can be cut or grafted."""
    return [n for n in g if kind_of(g, n).attach_slots]


def _swapped(g: nx.DiGraph, node: str) -> ModuleKind:
    """The kind the swap mutation turns ``node`` into."""
    return KINDS[kind_of(g, node).swap]


def _add(g: nx.DiGraph, rng: np.random.Generator, growth: GrowthConfig) -> bool:
    slots = free_slots(g)
    if not slots:
        return False
    parent, slot = slots[int(rng.integers(len(slots)))]
    kinds = grown_kinds(growth.kinds)
    jointed = [k for k in kinds if k.joint is not None and FRONT_SLOT in k.child_slots]
    ends = [k for k in kinds if k.passive]
    if jointed and ends and rng.random() < growth.limb:  # a limb: a joint, a passive end
        joint = pick_kind(rng, jointed, growth.kinds)
        h = _fresh(g, "h")
        g.add_node(h, type=joint.name, orientation=int(rng.choice(joint.grown_orientations)))
        g.add_edge(parent, h, slot=slot)
        b = _fresh(g, "b")
        g.add_node(b, type=pick_kind(rng, ends, growth.kinds).name, orientation=0)
        g.add_edge(h, b, slot=FRONT_SLOT)
    else:
        kind, orientation = random_module(rng, growth.kinds)
        n = _fresh(g)
        g.add_node(n, type=kind, orientation=orientation)
        g.add_edge(parent, n, slot=slot)
    return True


def _remove(g: nx.DiGraph, rng: np.random.Generator, growth: GrowthConfig) -> bool:
    nodes = _hanging(g)
    if not nodes:
        return False
    cut = nodes[int(rng.integers(len(nodes)))]
    g.remove_nodes_from(nx.descendants(g, cut) | {cut})
    return True


def _orientation(g: nx.DiGraph, rng: np.random.Generator, growth: GrowthConfig) -> bool:
    hinges = [n for n in g if kind_of(g, n).joint is not None]  # turning one turns its axis
    if not hinges:
        return False
    h = hinges[int(rng.integers(len(hinges)))]
    current = g.nodes[h]["orientation"]
    turns = [o for o in kind_of(g, h).orientations if o != current]
    g.nodes[h]["orientation"] = int(rng.choice(turns))
    return True


def _swap(g: nx.DiGraph, rng: np.random.Generator, growth: GrowthConfig) -> bool:
    """A brick becomes a hinge (only if its children hang from its front) or back."""
    options = [n for n in g if kind_of(g, n).swap is not None
               and set(children_by_slot(g, n)) <= set(_swapped(g, n).child_slots)]
    if not options:
        return False
    n = options[int(rng.integers(len(options)))]
    new = _swapped(g, n)
    g.nodes[n]["type"] = new.name
    if new.joint is not None:  # a new joint starts unturned; a new brick keeps the turn
        g.nodes[n]["orientation"] = 0
    g.nodes[n].pop("reversed", None)
    return True


@dataclass
class Birth:
    """A child genome and how it came about."""

    genome: nx.DiGraph
    crossover: bool
    mutations: list[str]
    failures: Counter = field(default_factory=Counter)  # reason -> failed attempts


def canonical(g: nx.DiGraph, name: str) -> nx.DiGraph:
    """Relabel nodes "core", "m1", "m2", ... in depth-first (slot) order.

    Children get clean ids whatever their parents were called; colours, which belong to
    a physical robot, are dropped.
    """
    root = root_of(g)
    order, stack = [root], [root]
    while stack:
        node = stack.pop()
        kids = [c for _, c in sorted(children_by_slot(g, node).items())]
        order.extend(kids)
        stack.extend(reversed(kids))
    label = {n: ("core" if n == root else f"m{i}") for i, n in enumerate(order)}
    out = nx.DiGraph(name=name)
    for n in order:
        out.add_node(label[n], **{k: v for k, v in g.nodes[n].items() if k != "color"})
        for parent in g.predecessors(n):
            out.add_edge(label[parent], label[n], slot=g.edges[parent, n]["slot"])
    return out


def subtree(g: nx.DiGraph, node: str) -> nx.DiGraph:
    """The subtree hanging from ``node``, its nodes in the genome's own order.

    (A networkx subgraph of a set would follow the set's order, which changes with
    Python's string hashing from one process to the next.)
    """
    keep = nx.descendants(g, node) | {node}
    out = nx.DiGraph()
    out.add_nodes_from((n, g.nodes[n]) for n in g if n in keep)
    out.add_edges_from((u, v, d) for u, v, d in g.edges(data=True) if u in keep and v in keep)
    return out


def crossover(a: nx.DiGraph, b: nx.DiGraph, rng: np.random.Generator) -> nx.DiGraph:
    """A's body with one of its subtrees replaced by one of B's, at A's attachment point.

    When A is a bare core, B's subtree goes onto a free slot of A's core.
    """
    child = nx.relabel_nodes(a, {n: f"a.{n}" for n in a}, copy=True)
    donor_nodes = _hanging(b)
    if not donor_nodes:
        return child
    donor = donor_nodes[int(rng.integers(len(donor_nodes)))]
    graft = nx.relabel_nodes(subtree(b, donor), lambda n: f"b.{n}", copy=True)
    targets = _hanging(child)
    if targets:
        cut = targets[int(rng.integers(len(targets)))]
        (parent,) = child.predecessors(cut)
        slot = child.edges[parent, cut]["slot"]
        child.remove_nodes_from(nx.descendants(child, cut) | {cut})
    else:
        parent, slot = free_slots(child)[int(rng.integers(len(free_slots(child))))]
    child.update(graft)
    child.add_edge(parent, f"b.{donor}", slot=slot)
    return child


def mutate(g: nx.DiGraph, rng: np.random.Generator, config: MutationConfig,
           growth: GrowthConfig | None = None) -> tuple[nx.DiGraph, list[str]]:
    """Apply each operator with its probability; returns the genome and what was done."""
    g = g.copy()
    growth = growth or GrowthConfig()
    done = []
    for name, _, _ in MUTATIONS:
        if rng.random() < getattr(config, name) and OPERATORS[name](g, rng, growth):
            done.append(name)
    return g, done


def _genome(out: Any, what: str) -> nx.DiGraph:
    """What a part of the user's made, if it is a genome; else one line naming the part."""
    if not isinstance(out, nx.DiGraph):
        raise InputError(f"{what} returned {type(out).__name__}, not a genome (a "
                         "networkx.DiGraph)")
    return out


def cross(a: nx.DiGraph, b: nx.DiGraph, rng: np.random.Generator,
          config: ReproductionConfig) -> nx.DiGraph:
    """The child of ``a`` and ``b`` by the configured recombination (the user's is given
    copies and checked to return a genome)."""
    fn, source = CROSSOVERS.resolve(config.recombination)
    if source.module is None:
        return fn(a, b, rng)
    what = f"crossover {config.recombination}"
    return _genome(call_user(what, fn, a.copy(), b.copy(), rng), what)


def apply_operators(g: nx.DiGraph, rng: np.random.Generator, config: ReproductionConfig
                    ) -> tuple[nx.DiGraph, list[str]]:
    """The user's operators, each with its probability, in the order of their names; a
    failure or anything but a genome is one line naming the operator."""
    done = []
    for name in sorted(config.operators):
        if rng.random() >= config.operators[name]:
            continue
        what = f"reproduction operator {name}"
        g = _genome(call_user(what, OPERATORS.resolve(name)[0], g.copy(), rng), what)
        done.append(name)
    return g, done


def make_child(a: nx.DiGraph, b: nx.DiGraph | None, rng: np.random.Generator,
               config: ReproductionConfig,
               name: str = "child") -> Birth:
    """Crossover (with probability ``config.crossover`` when there is a second parent) and
    mutation, repeated until the child is buildable (at most ``config.attempts`` times).

    Raises GenomeError when no attempt succeeds.
    """
    failures: Counter = Counter()
    for _ in range(config.attempts):
        crossed = b is not None and rng.random() < config.crossover
        child = cross(a, b, rng, config) if crossed else a.copy()
        child, ops = mutate(child, rng, config.mutation, config.growth)
        child, own = apply_operators(child, rng, config) if config.operators else (child, [])
        reason = _unbuildable(child, config.max_modules)
        if reason is None:
            return Birth(canonical(child, name), crossed, ops + own, failures)
        failures[f"{reason} after {', '.join(own)}" if own else reason] += 1
    raise GenomeError(f"no buildable child in {config.attempts} attempts "
                      f"({', '.join(f'{k}: {v}' for k, v in failures.most_common())})")


def _unbuildable(g: nx.DiGraph, max_modules: int) -> str | None:
    """Why a genome cannot be born, as a short category, or None."""
    try:
        validate(g, max_modules=max_modules)
        build_body(g)
    except GenomeError as e:
        text = str(e)
        for key, reason in (("maximum", "too many modules"), ("grid cell", "grid collision"),
                            ("overlap in space", "parts overlap")):
            if key in text:
                return reason
        return "invalid genome"
    return None
