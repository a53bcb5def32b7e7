"""Mature life's settings: selection (``[selection]``) and reproduction
(``[reproduction]``), with the registries of their parts.

tol's own parts are declared here by name (their code, in :mod:`tol.evolution.selection`
and :mod:`tol.evolution.reproduction`, is imported on first use), so that a settings tree
lists them and a command's help imports neither numpy nor networkx.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

from tol.core.errors import InputError
from tol.core.registry import Registry
from tol.core.settings import ConfigError, Node, fields_after, setting
from tol.genome.modules import DEFAULT_MAX_MODULES, KINDS, grown_kinds

# -- selection ------------------------------------------------------------------------------

PARENTS = Registry("parent selection", builtins={
    name: f"tol.evolution.selection:{name}" for name in ("tournament", "roulette", "uniform")})
SURVIVORS = Registry("survivor selection", builtins={
    "generational": "tol.evolution.selection:generational",
    "steady-state": "tol.evolution.selection:steady_state"})

DESCRIPTORS = ("modules", "hinges", "bricks", "limbs")  # a Member's traits a grid can be over


@dataclass(frozen=True)
class ArchiveConfig(Node):
    """MAP-Elites' grid over body traits (:mod:`tol.evolution.archive`)."""

    descriptors: tuple[str, ...] = setting(("limbs", "hinges"), "the body traits the grid "
                                           f"is over, of {', '.join(DESCRIPTORS)}")
    bins: tuple[int, ...] = setting((6, 8), "cells along each descriptor", low=1, high=1000)
    low: tuple[float, ...] = setting((0.0, 0.0), "each descriptor's lowest value (lower ones "
                                     "fall in the first cell)", low=0.0, high=1e6)
    high: tuple[float, ...] = setting((6.0, 16.0), "each descriptor's highest value (higher "
                                      "ones fall in the last cell)", low=0.0, high=1e6)

    def check(self) -> None:
        for d in self.descriptors:
            if d not in DESCRIPTORS:
                raise ConfigError("descriptors", f"{d!r} is not a body trait "
                                  f"({', '.join(DESCRIPTORS)})")
        if len(set(self.descriptors)) < len(self.descriptors) or not self.descriptors:
            raise ConfigError("descriptors", "name each trait once, at least one")
        for key in ("bins", "low", "high"):
            if len(getattr(self, key)) != len(self.descriptors):
                raise ConfigError(key, f"one per descriptor ({len(self.descriptors)})")
        if any(lo >= hi for lo, hi in zip(self.low, self.high, strict=True)):
            raise ConfigError("high", "each must be above its low")

    @property
    def cells(self) -> int:
        return math.prod(self.bins)


@dataclass(frozen=True)
class SelectionConfig(Node):
    """Mature life: who mates, who survives."""

    mode: Literal["generational", "asynchronous", "map_elites"] = setting(
        "generational", "'generational', 'asynchronous' (a child whenever a worker is free, "
        "joining at once: steady state; survivors and elitism do not apply) or 'map_elites' "
        "(the population is the archive: the best of each cell of [selection.archive]; "
        "needs pip install 'tol[qd]')")
    parents: str = setting("tournament", "parent selection: "
                           f"{', '.join(map(repr, PARENTS.names()))} or 'module:function' "
                           "for your own: f(population, rng, selection) -> one member")
    tournament: int = setting(2, "entrants per parent tournament", low=1)
    survivors: str = setting(
        "generational", "survivor selection: "
        f"{', '.join(map(repr, SURVIVORS.names()))} (generational: the elitism best parents "
        "and the best offspring; steady-state: the best of parents and offspring, mu + "
        "lambda) or 'module:function' for your own: f(parents, children, size, selection) "
        "-> members")
    elitism: int = setting(1, "parents that survive a generational replacement", low=0)
    archive: ArchiveConfig = setting(ArchiveConfig, "mode 'map_elites': the grid")
    world_change: Literal["rescore", "keep"] = setting(
        "rescore", "when [[world.changes]] changes the world: 'rescore' replays every "
        "survivor's learned controller in the new world before selection (no new learning), "
        "or 'keep' the fitness from the world it learned in")

    def check(self) -> None:
        for key, registry in (("parents", PARENTS), ("survivors", SURVIVORS)):
            try:
                registry.check(getattr(self, key))
            except InputError as e:
                raise ConfigError(key, str(e)) from None


# -- reproduction ---------------------------------------------------------------------------

# tol's mutation operators, in the order a child draws them: name, default probability per
# child, what it does. Each is ``_NAME(genome, rng, growth)`` in tol.evolution.reproduction,
# which changes the genome in place and says whether it applied (a bare core has nothing to
# remove).
MUTATIONS = (("add", 0.3, "add a limb (hinge and brick) or a module at a free slot"),
             ("remove", 0.15, "remove a subtree"), ("orientation", 0.2, "turn a hinge"),
             ("swap", 0.15, "swap a brick for a hinge or back"))

# Every reproduction operator, found by name: tol's mutations and any ``module:function``
# of the user's (``[reproduction] operators``).
OPERATORS = Registry("reproduction operator", builtins={
    name: f"tol.evolution.reproduction:_{name}" for name, _, _ in MUTATIONS})
CROSSOVERS = Registry("crossover", builtins={"subtree": "tol.evolution.reproduction:crossover"})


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


@fields_after(None, ((name, float, setting(p, about, low=0.0, high=1.0))
                    for name, p, about in MUTATIONS))
class MutationConfig(Node):
    """Probability of each mutation operator per child (applied independently, in this
    order): one setting per operator of :data:`MUTATIONS`."""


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


def operator_sources(config: ReproductionConfig) -> dict[str, dict[str, Any]]:
    """The record of the crossover and of each operator of the user's, by ``crossover``
    and ``operator NAME``."""
    return {"crossover": CROSSOVERS.resolve(config.recombination)[1].to_dict(),
            **{f"operator {name}": OPERATORS.resolve(name)[1].to_dict()
               for name in sorted(config.operators)}}
