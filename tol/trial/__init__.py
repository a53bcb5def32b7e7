"""Trials: a body with a controller in a world for a while, scored by the world's task.

The names below are imported on first use: the settings are wanted by every command
line, the evaluator (and MuJoCo with it) only where trials run.
"""

from __future__ import annotations

from tol.core.lazy import exports

_EXPORTS = {"TrialConfig": "tol.trial.config", "WorldConfig": "tol.trial.config",
            "Evaluator": "tol.trial.evaluate"}
__all__ = sorted(_EXPORTS)
__getattr__ = exports('tol.trial', _EXPORTS)
