"""Figures and files made from stored results, for commands and notebooks alike."""

from tol.core.lazy import exports

BEST_N = 5  # how many of the best a query returns unless asked (here: help reads it light)

_EXPORTS = {name: "tol.lab.analysis.queries" for name in
            ("best", "body_traits", "fitness_by_generation", "learning_delta", "lineage",
             "render_tree", "summary")}
__all__ = sorted(_EXPORTS)
__getattr__ = exports("tol.lab.analysis", _EXPORTS)
