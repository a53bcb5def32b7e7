"""Mature life and the generations: reproduction, inheritance, selection and the loop.

The names below are imported on first use, so that importing a small part of this
package (the experiment's settings, say, as every command line does) stays cheap.
"""

from __future__ import annotations

from tol.core.lazy import exports

_EXPORTS = {
    "ExperimentConfig": "tol.evolution.experiment",
    "load_experiment": "tol.evolution.experiment",
    "evolve": "tol.evolution.loop",
    "run_experiment": "tol.evolution.loop",
}
__all__ = sorted(_EXPORTS)
__getattr__ = exports('tol.evolution', _EXPORTS)
