"""The tasks, found by name: tol's own declared here (their code, in
:mod:`tol.trial.task`, imported on first use) and any ``module:function`` of the user's.

What a task is, and the checks every score is held to, are in :mod:`tol.trial.task`; here
is only what a settings tree needs to list and check the names, so that a command's help
imports no numpy."""

from __future__ import annotations

from tol.core.registry import Registry

TASKS = Registry("task", default="directed", builtins={
    "directed": "tol.trial.task:directed", "distance": "tol.trial.task:distance",
    "efficient": "tol.trial.task:efficient"})


def check_task_name(name: str) -> None:
    TASKS.check(name)
