"""Mature life: who mates and who survives, as parts a researcher replaces.

Parent selection picks one member of the population it is given (tol asks twice per
child, the second time without the first parent); survivor selection picks the next
population from the parents and the children that learned. Each is a function found by
name on a :class:`~tol.core.registry.Registry`: tol's own (``tournament``, ``roulette``,
``uniform``; ``generational``, ``steady-state``) or ``module:name`` of the user's, recorded
and checked like every other part. They see the population as :class:`Member` views
(fitness, body traits, age, lineage), never the stored rows, and draw every random
choice from the generator they are given, so a run stays reproducible and resumes
exactly; what they return is checked before it is used.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from tol.core.errors import InputError
from tol.core.registry import call_user
from tol.evolution.config import PARENTS, SURVIVORS, SelectionConfig


@dataclass(frozen=True)
class Member:
    """What selection sees of an individual: its fitness (in the world it lives in now),
    its body's traits, when it was born and of whom."""

    id: int
    key: str  # "g3-i7": born in generation 3, the 8th of its generation
    fitness: float
    born: int
    modules: int
    hinges: int
    bricks: int
    limbs: int
    parents: tuple[int | None, int | None]
    origin: str

    @classmethod
    def of(cls, ind: Any) -> Member:
        return cls(ind.id, ind.key, ind.fitness, ind.born, ind.modules, ind.hinges,
                   ind.bricks, ind.limbs, (ind.parent1_id, ind.parent2_id), ind.origin)


def birth_order(ind: Any) -> tuple[int, int]:
    """(generation, index) from the key "g3-i7": fixed, unlike database ids, which follow
    the order in which results arrived."""
    gen, index = ind.key[1:].split("-i")
    return int(gen), int(index)


def rank_key(ind: Any) -> tuple[float, int, int]:
    """Best first: higher fitness, then the earlier-born (a deterministic tie-break)."""
    gen, index = birth_order(ind)
    return (ind.fitness if ind.fitness is not None else -np.inf, -gen, -index)


# -- parent selection: one member of ``pool`` ----------------------------------------------


def tournament(pool: Sequence[Member], rng: np.random.Generator,
               selection: SelectionConfig) -> Member:
    """The best of ``selection.tournament`` entrants drawn with replacement."""
    entrants = [pool[int(i)] for i in rng.integers(len(pool), size=selection.tournament)]
    return max(entrants, key=rank_key)


def roulette(pool: Sequence[Member], rng: np.random.Generator,
             selection: SelectionConfig) -> Member:
    """Fitness-proportional, on fitness shifted so that the worst has a small share."""
    f = np.array([m.fitness for m in pool], dtype=float)
    share = f - f.min() + 1e-9 + 1e-3 * (np.ptp(f) or 1.0)
    return pool[int(rng.choice(len(pool), p=share / share.sum()))]


def uniform(pool: Sequence[Member], rng: np.random.Generator,
            selection: SelectionConfig) -> Member:
    """Any member, each as likely: selection pressure only from survival."""
    return pool[int(rng.integers(len(pool)))]


def pick_parents(selection: SelectionConfig, members: Sequence[Member],
                 rng: np.random.Generator) -> tuple[Member, Member]:
    """Two parents by the configured selection, the second chosen without the first (but
    from everyone when the first is alone); what it returns is checked."""
    pick = PARENTS.resolve(selection.parents)[0]
    a = _chosen(selection.parents, pick, members, rng, selection)
    rest = [m for m in members if m.id != a.id] or list(members)
    return a, _chosen(selection.parents, pick, rest, rng, selection)


def _chosen(name: str, pick: Callable[..., Any], pool: Sequence[Member],
            rng: np.random.Generator, selection: SelectionConfig) -> Member:
    got = call_user(f"parent selection {name}", pick, list(pool), rng, selection)
    if not isinstance(got, Member) or got not in pool:
        raise InputError(f"parent selection {name} returned {_what(got)}, not a member of "
                         "the population it was given")
    return got


# -- survivor selection: the next population ----------------------------------------------


def generational(parents: Sequence[Member], children: Sequence[Member], size: int,
                 selection: SelectionConfig) -> list[Member]:
    """The ``elitism`` best parents and the best children; more parents where too few
    children learned."""
    elite = sorted(parents, key=rank_key, reverse=True)[: selection.elitism]
    fill = sorted(children, key=rank_key, reverse=True)[: size - len(elite)]
    if len(elite) + len(fill) < size:  # too few viable children: keep more parents
        rest = [p for p in sorted(parents, key=rank_key, reverse=True) if p not in elite]
        fill += rest[: size - len(elite) - len(fill)]
    return elite + fill


def steady_state(parents: Sequence[Member], children: Sequence[Member], size: int,
                 selection: SelectionConfig) -> list[Member]:
    """The best ``size`` of parents and children together (mu + lambda)."""
    return sorted([*parents, *children], key=rank_key, reverse=True)[:size]


def pick_survivors(selection: SelectionConfig, parents: Sequence[Member],
                   children: Sequence[Member], size: int) -> list[Member]:
    """The next population by the configured survivor selection, checked: distinct
    members of the parents and children, ``size`` of them (all there are, if fewer)."""
    name = selection.survivors
    got = call_user(f"survivor selection {name}", SURVIVORS.resolve(name)[0], list(parents),
                    list(children), size, selection)
    given = [*parents, *children]
    if not isinstance(got, list | tuple) or not all(isinstance(m, Member) and m in given
                                                    for m in got):
        raise InputError(f"survivor selection {name} returned {_what(got)}, not a list of "
                         "members of the parents and children it was given")
    if len({m.id for m in got}) != len(got) or len(got) != min(size, len(given)):
        raise InputError(f"survivor selection {name} returned {len(got)} members "
                         f"({len({m.id for m in got})} distinct); the population takes "
                         f"{min(size, len(given))} distinct ones")
    return list(got)


def _what(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."
