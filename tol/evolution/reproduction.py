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
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal

import networkx as nx
import numpy as np

from tol.body.layout import build_body
from tol.core.errors import InputError
from tol.core.registry import Registry, call_user
from tol.core.settings import ConfigError, Node, fields_after, setting
from tol.genome.graph import children_by_slot, kind_of, root_of
from tol.genome.modules import (
    DEFAULT_MAX_MODULES,
    FRONT_SLOT,
    KINDS,
    ModuleKind,
    grown_kinds,
)
from tol.genome.random import free_slots, pick_kind, random_module
from tol.genome.validate import GenomeError, validate


@dataclass(frozen=True)
class GrowthConfig(Node):
    """What new modules are: in random genomes and in the add mutation."""

    limb: float = setting(0.5, "chance that the add mutation grows a limb (a joint with a "
                          "passive end) rather than one module", low=0.0, high=1.0)
    kinds: dict[str, Any] = setting(dict, "each kind's share of new modules, by name (kinds "
                                    "not named keep their own grow_weight: brick 0.5, hinge "
                                    "0.5)")

    def check(self) -> None:
        for name, weight in self.kinds.items():
            if name not in KINDS or not KINDS[name].attach_slots:
                raise ConfigError(f"kinds.{name}", f"not a kind that can be grown (kinds: "
                                  f"{', '.join(k for k in KINDS if KINDS[k].attach_slots)})")
            if isinstance(weight, bool) or not isinstance(weight, int | float) or weight < 0:
                raise ConfigError(f"kinds.{name}", f"must be a share of 0 or more, got "
                                  f"{weight!r}")
        if not grown_kinds(self.kinds):
            raise ConfigError("kinds", "leaves no kind to grow")


@dataclass(frozen=True)
class Mutation:
    """One of tol's mutation operators: its default probability per child, what it does,
    and ``apply(genome, rng, growth)``, which changes the genome in place and says whether
    it applied (a bare core has nothing to remove)."""

    name: str
    probability: float
    about: str
    apply: Callable[[nx.DiGraph, np.random.Generator, GrowthConfig], bool]


# Every reproduction operator, found by name: tol's mutations, registered below in the
# order a child draws them, and any ``module:function`` of the user's
# (``[reproduction] operators``).
OPERATORS = Registry("reproduction operator")


def mutation(name: str, probability: float, about: str
             ) -> Callable[[Callable[..., bool]], Callable[..., bool]]:
    """``@mutation("add", 0.3, "...")`` on a built-in operator: registered, and given its
    probability setting in ``[reproduction.mutation]``."""
    def add(fn: Callable[..., bool]) -> Callable[..., bool]:
        OPERATORS.register(name)(Mutation(name, probability, about, fn))
        return fn
    return add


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


@mutation("add", 0.3, "add a limb (hinge and brick) or a module at a free slot")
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


@mutation("remove", 0.15, "remove a subtree")
def _remove(g: nx.DiGraph, rng: np.random.Generator, growth: GrowthConfig) -> bool:
    nodes = _hanging(g)
    if not nodes:
        return False
    cut = nodes[int(rng.integers(len(nodes)))]
    g.remove_nodes_from(nx.descendants(g, cut) | {cut})
    return True


@mutation("orientation", 0.2, "turn a hinge")
def _orientation(g: nx.DiGraph, rng: np.random.Generator, growth: GrowthConfig) -> bool:
    hinges = [n for n in g if kind_of(g, n).joint is not None]  # turning one turns its axis
    if not hinges:
        return False
    h = hinges[int(rng.integers(len(hinges)))]
    current = g.nodes[h]["orientation"]
    turns = [o for o in kind_of(g, h).orientations if o != current]
    g.nodes[h]["orientation"] = int(rng.choice(turns))
    return True


@mutation("swap", 0.15, "swap a brick for a hinge or back")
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


@fields_after(None, ((m.name, float, setting(m.probability, m.about, low=0.0, high=1.0))
                    for m in OPERATORS.values()))
class MutationConfig(Node):
    """Probability of each mutation operator per child (applied independently, in this
    order): one setting per operator registered above."""


MAX_ATTEMPTS = 10_000  # each try builds a body: more would take minutes per child


@dataclass(frozen=True)
class ReproductionConfig(Node):
    """Morphogenesis: how parents' genomes become a child's, and what it inherits."""

    crossover: float = setting(0.7, "probability of crossover when there are two parents",
                               low=0.0, high=1.0)
    recombination: str = setting(
        "subtree", "how crossover makes a child of two parents: 'subtree' (a subtree of the "
        "second replaces one of the first) or module:function f(a, b, rng) returning a "
        "genome, checked by tol like every child")
    max_modules: int = setting(25, "largest body a child may have", low=1,
                               high=DEFAULT_MAX_MODULES)
    attempts: int = setting(50, "tries at a buildable child before cloning the first parent",
                            high=MAX_ATTEMPTS,
                            low=1)
    inherit: Literal["weights", "samples", "both", "none"] | bool = setting(
        True, "what a newborn's learning starts from: 'weights', the parents' learned weights "
        "(Lamarckian; also true); 'samples', the parents' best trials re-evaluated on the "
        "child; 'both'; 'none', from scratch (Darwinian; also false)")
    samples: int = setting(5, "inherit 'samples' or 'both': each parent's best trials that "
                           "open the child's learning", low=1, high=1000)
    mutation: MutationConfig = setting(MutationConfig, "mutation operators")
    growth: GrowthConfig = setting(GrowthConfig, "what new modules are")
    operators: dict[str, float] = setting(
        dict, "operators of your own, each with its probability ({\"module:function\" = "
        "0.2}): f(genome, rng) returns a genome, applied after tol's mutations and checked "
        "by tol (an invalid child is tried again)")

    def check(self) -> None:
        try:
            CROSSOVERS.check(self.recombination)
        except InputError as e:
            raise ConfigError("recombination", str(e)) from None
        for name, p in self.operators.items():
            if name in OPERATORS:
                raise ConfigError(f"operators.{name}", f"tol's own operator: its probability "
                                  f"is mutation.{name}")
            try:
                OPERATORS.check(name)
            except InputError as e:
                raise ConfigError(f"operators.{name}", str(e)) from None
            if isinstance(p, bool) or not isinstance(p, int | float) or not 0 <= p <= 1:
                raise ConfigError(f"operators.{name}", f"a probability from 0 to 1, got {p!r}")

    @property
    def weights(self) -> bool:
        """Whether a child starts from its parents' learned weights."""
        return self.inherit in (True, "weights", "both")

    @property
    def inherits_samples(self) -> bool:
        """Whether a child's learning opens with its parents' best trials."""
        return self.inherit in ("samples", "both")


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


# Every way of crossing two parents, found by name: tol's and any ``module:function``.
CROSSOVERS = Registry("crossover")


@CROSSOVERS.register("subtree")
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
    for op in OPERATORS.values():
        if rng.random() < getattr(config, op.name) and op.apply(g, rng, growth):
            done.append(op.name)
    return g, done


def operator_sources(config: ReproductionConfig) -> dict[str, dict[str, Any]]:
    """The record of the crossover and of each operator of the user's, by ``crossover``
    and ``operator NAME``."""
    return {"crossover": CROSSOVERS.resolve(config.recombination)[1].to_dict(),
            **{f"operator {name}": OPERATORS.resolve(name)[1].to_dict()
               for name in sorted(config.operators)}}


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
