"""Genomes: a robot's body plan as a networkx directed tree of modules.

Nodes are modules (``core``, ``brick``, ``hinge``) with an ``orientation`` in degrees
about their attachment axis; an edge goes from parent to child and carries the
parent's ``slot``. See :mod:`tol.genome.modules` for the kinds and their slots.

The names below are imported on first use (networkx with them), so that a command's help
loads none of it.
"""

from __future__ import annotations

from tol.core.lazy import exports

_EXPORTS = {
    "add_module": "tol.genome.graph", "new_genome": "tol.genome.graph",
    "root_of": "tol.genome.graph", "SEED_ROBOTS": "tol.genome.names",
    "find_genome": "tol.genome.io", "genome_from_dict": "tol.genome.io",
    "genome_to_dict": "tol.genome.io", "load_genome": "tol.genome.io",
    "save_genome": "tol.genome.io", "BRICK": "tol.genome.modules", "CORE": "tol.genome.modules",
    "HINGE": "tol.genome.modules", "KINDS": "tol.genome.modules",
    "GenomeError": "tol.genome.checks", "validate": "tol.genome.checks"}
__all__ = sorted(_EXPORTS)
__getattr__ = exports('tol.genome', _EXPORTS)
