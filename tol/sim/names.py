"""The names the model builder (:mod:`tol.sim.model`) gives elements of its own.

A module's id names the MuJoCo elements made for it (a hinge's link, joint and servo,
after its robot's prefix), so a module called like one of the builder's own elements
(the robot's ``core`` body, its free joint ``root``, the ``world``) would make two
elements of one name, and the model would not compile. The names come from the builder
itself, so the rule stays right when it changes. It is checked where genomes enter
(a command's genome argument, the genomes an experiment or comparison file names): the
genome package, below this one, cannot ask the builder. :func:`check_genome` is that
check for a genome a file names: it loads, keeps clear of the builder's names and builds.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

import networkx as nx

from tol.body.layout import build_body
from tol.core.errors import InputError
from tol.core.settings import ConfigError
from tol.core.shipped import GENOMES
from tol.genome.graph import root_of
from tol.genome.io import find_genome, load_genome
from tol.genome.validate import GenomeError


@cache
def builder_names() -> frozenset[str]:
    """The names of the bodies, joints and actuators in the model of a lone core: the
    kinds of element a module's id names, less those named after a module."""
    from tol.genome.graph import new_genome
    from tol.sim.model import build_model

    spec = build_model(build_body(new_genome())).spec
    return frozenset(e.name for elements in (spec.bodies, spec.joints, spec.actuators)
                     for e in elements if e.name)


def check_builder_names(g: nx.DiGraph) -> nx.DiGraph:
    """``g`` unless a module other than the core (whose id names none of its elements)
    takes a name the builder gives an element of its own; swap mutation can turn any of
    them into a hinge, whose id names its link, joint and servo."""
    core = root_of(g)
    for n in g.nodes:
        if n != core and n in builder_names():
            raise GenomeError(f"module {n!r}: the model builder gives this name to an element "
                              f"of its own (taken: {', '.join(sorted(builder_names()))})")
    return g


def read_genome(arg: str | Path) -> nx.DiGraph:
    """Load a genome given as a path or a seed name, refusing ids the model builder
    takes (see :mod:`tol.sim.names`)."""
    genome = load_genome(arg)
    try:
        return check_builder_names(genome)
    except InputError as e:
        raise InputError(f"{arg}: {e}") from None


@cache
def check_genome(name: str, key: str) -> None:
    """A genome named in a file must load, leave the model builder its names and build
    (each is read once per process)."""
    try:
        path = find_genome(name)
        genome = load_genome(path)
        if path.parent != GENOMES:  # the shipped ones are tested: --help needs no MuJoCo
            check_builder_names(genome)
        build_body(genome)
    except InputError as e:
        raise ConfigError(key, f"genome {name!r}: {e}") from None
