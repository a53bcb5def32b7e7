"""The brains, found by name: tol's own declared here (their code, in
:mod:`tol.brain.brains`, imported on first use) and any ``module:Name`` of the user's.

What a brain is, and the checks every one is held to, are in :mod:`tol.brain.brains`;
here is only what a settings tree needs to list and check the names (and the CPG's
choice of step), so that a command's help imports no numpy."""

from __future__ import annotations

from typing import Any, Literal

from tol.core.registry import Registry

DEFAULT_BRAIN = "cpg"  # the paper's, and every run stored before brains were parts
CPGUpdate = Literal["exact", "literal"]  # the CPG step: matrix exponential, or the Euler step


def _brain_contract(obj: Any) -> str | None:
    missing = [m for m in ("n_params", "outputs") if not callable(getattr(obj, m, None))]
    return (f"has no {', '.join(missing)} (a brain has n_params(body) and "
            "outputs(body, params, trial, n_steps))") if missing else None


BRAINS = Registry("brain", _brain_contract, default=DEFAULT_BRAIN, builtins={
    "cpg": "tol.brain.brains:CPGBrain", "sine": "tol.brain.brains:SineBrain"})


def check_brain_name(name: str) -> None:
    BRAINS.check(name)
