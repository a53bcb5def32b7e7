"""Figures and files made from stored results, for commands and notebooks alike."""

from tol.core.lazy import exports

# here, not beside the code that uses them, because the command line's help reads them
BEST_N = 5  # how many of the best a query returns unless asked
ALPHA = 0.05  # the tests' level, for the seeds a comparison needs
POWER = 0.8  # the chance of a decision those seeds give

_EXPORTS = {name: "tol.lab.analysis.queries" for name in
            ("best", "body_traits", "fitness_by_generation", "learning_delta", "lineage",
             "render_tree", "summary")}
__all__ = sorted(_EXPORTS)
__getattr__ = exports("tol.lab.analysis", _EXPORTS)
