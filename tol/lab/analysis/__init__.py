"""Figures and files made from stored results, for commands and notebooks alike."""

from tol.core.lazy import exports

_EXPORTS = {name: "tol.lab.analysis.queries" for name in
            ("best", "body_traits", "fitness_by_generation", "learning_delta", "lineage",
             "render_tree", "summary")}
__all__ = sorted(_EXPORTS)
__getattr__ = exports("tol.lab.analysis", _EXPORTS)
