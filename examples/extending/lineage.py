"""Selection and reproduction of one's own: the youngest mate, the oldest survive, and an
operator that grows a second tail.

Used by lineage.toml: ``[selection] parents = "lineage:youngest"``, ``survivors =
"lineage:oldest_first"`` and ``[reproduction.operators] "lineage:double_tail" = 0.5``.
"""

from tol.genome import add_module
from tol.genome.modules import FRONT_SLOT


def youngest(pool, rng, selection):
    """A parent among the members born last; every random choice from ``rng``."""
    newest = max(m.born for m in pool)
    young = [m for m in pool if m.born == newest]
    return young[int(rng.integers(len(young)))]


def oldest_first(parents, children, size, selection):
    """The next population: the earliest-born first, whatever their fitness."""
    return sorted([*parents, *children], key=lambda m: (m.born, m.key))[:size]


def double_tail(genome, rng):
    """A brick on the front of a module that has none there (tol checks the child)."""
    free = [n for n in genome.nodes
            if not any(genome.edges[n, c].get("slot") == FRONT_SLOT for c in genome.successors(n))
            and genome.nodes[n]["type"] == "brick"]
    if free:
        add_module(genome, free[int(rng.integers(len(free)))], FRONT_SLOT,
                   f"tail{genome.number_of_nodes()}", "brick")
    return genome
