"""Quality diversity: MAP-Elites over body traits, on pyribs' grid archive.

With ``[selection] mode = "map_elites"`` a generation's population is the archive: the
fittest individual found so far in each cell of a grid over body traits
(``[selection.archive]``: which traits, the bins of each, their range; values beyond a
range fall in its edge cells). Parents are drawn from the elites by ``selection.parents``
(MAP-Elites' own choice is ``"uniform"``), every newborn learns as usual and then enters
the archive: it takes its cell if the cell is empty or it is fitter than the elite there
(a tie keeps the earlier-born, as they enter in birth order). The archive of every
generation is stored as that generation's population with each elite's cell, so a
resume rebuilds it exactly. Its QD-score is the sum over the elites of fitness -
:data:`~tol.trial.result.FAILED_FITNESS` (below any fitness a trial that moved has), its
coverage the share of cells filled.

pyribs (the ``ribs`` package, Tjanaka et al., 2023) is an extra, ``pip install
'tol[qd]'``, since it brings numba; it is imported only in this mode.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from tol.core.errors import InputError
from tol.evolution.config import ArchiveConfig
from tol.evolution.selection import Member, birth_order
from tol.trial.result import FAILED_FITNESS


def grid(config: ArchiveConfig) -> Any:
    """An empty pyribs grid archive of these cells (the solution: an individual's id)."""
    try:
        from ribs.archives import GridArchive
    except ImportError:
        raise InputError("selection.mode = 'map_elites' needs pyribs: pip install "
                         "'tol[qd]'") from None
    return GridArchive(solution_dim=1, dims=list(config.bins),
                       ranges=list(zip(config.low, config.high, strict=True)),
                       qd_score_offset=FAILED_FITNESS)


def elites(config: ArchiveConfig, parents: Sequence[Member], children: Sequence[Member]
           ) -> list[tuple[Member, int]]:
    """The archive the parents (last generation's elites) and the children make: each
    cell's fittest member, with its cell, in the order of the cells."""
    archive, members = grid(config), {m.id: m for m in [*parents, *children]}
    for m in sorted(members.values(), key=birth_order):  # a tie keeps the earlier-born
        if m.fitness is not None:
            archive.add([[float(m.id)]], [m.fitness],
                        [[float(getattr(m, d)) for d in config.descriptors]])
    data = archive.data()
    found = sorted(zip(data["index"], data["solution"][:, 0], strict=True))
    return [(members[int(ident)], int(cell)) for cell, ident in found]

