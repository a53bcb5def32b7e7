"""Genomes: a robot's body plan as a networkx directed tree of modules.

Nodes are modules (``core``, ``brick``, ``hinge``) with an ``orientation`` in degrees
about their attachment axis; an edge goes from parent to child and carries the
parent's ``slot``. See :mod:`tol.genome.modules` for the kinds and their slots.
"""

from tol.genome.graph import add_module, new_genome, root_of
from tol.genome.io import (
    SEED_ROBOTS,
    find_genome,
    genome_from_dict,
    genome_to_dict,
    load_genome,
    save_genome,
)
from tol.genome.modules import BRICK, CORE, HINGE, KINDS
from tol.genome.validate import GenomeError, validate

__all__ = [
    "BRICK",
    "CORE",
    "HINGE",
    "KINDS",
    "SEED_ROBOTS",
    "GenomeError",
    "add_module",
    "find_genome",
    "genome_from_dict",
    "genome_to_dict",
    "load_genome",
    "new_genome",
    "root_of",
    "save_genome",
    "validate",
]
