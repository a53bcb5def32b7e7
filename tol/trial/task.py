"""Tasks: what a trial's trajectory is worth, chosen by ``[world] task``.

A task takes the core's trajectory, an (n, 3) array in metres in the robot's starting
frame (the start at the origin, x East, y North, z up; the robot faces North at the
start), sampled at the controller's rate with t = 0 first, and returns the fitness and
its named parts. Built-in:

- ``"directed"`` (the paper's, the default): directed locomotion towards
  ``world.target_angle`` (:func:`tol.trial.fitness.directed_locomotion`); its parts are
  ``delta``, ``e1``, ``e2`` and ``e3``.
- ``"distance"``: the straight-line distance in the ground plane between the first and
  the last position, whatever the direction (the fitness equals ``displacement``).

A task of the user's own is ``task = "module:function"``: ``function(trajectory)``
returns a number, or a dict with ``fitness`` and other named numbers, all finite and at
most :data:`MAX_FITNESS` in size. What every trial has whatever the task
(``displacement``, ``path_length``, ``final_position``, ...: the
:data:`~tol.trial.result.SUMMARY_KEYS`) is measured by the trial itself, so no part may
take one of those names.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable
from dataclasses import dataclass
from numbers import Real
from typing import Any

import numpy as np

from tol.errors import InputError
from tol.plugins import Registry, Source, builtin, call_user
from tol.trial.fitness import directed_locomotion
from tol.trial.result import SUMMARY_KEYS

Score = dict[str, float]  # "fitness" and the task's other parts
# The largest size of a fitness or part: BO's GP squares fitness values, and a square
# beyond the float range (1.8e308) would break its surrogate.
MAX_FITNESS = 1e150


class TaskError(InputError):
    """A task that returned something other than finite numbers (or raised)."""


@dataclass(frozen=True)
class Task:
    """A task ready to score trajectories, and the code it comes from."""

    name: str
    score: Callable[[np.ndarray, float], Score]  # (trajectory, target angle) -> parts
    source: Source

    def __call__(self, trajectory: np.ndarray, target_angle: float) -> Score:
        """The fitness and parts, checked; raises :class:`TaskError` naming the task."""
        value = self.score(trajectory, target_angle) if self.source.module is None else \
            call_user(f"task {self.name}", self.score, trajectory, target_angle, error=TaskError)
        return checked_score(value, self.name)


# Every task, found by name: tol's own registered by :func:`task` beside their functions
# below, and a function of the user's, ``f(trajectory)``.
TASKS = Registry("task")


def task(name: str) -> Callable[[Callable[[np.ndarray, float], Score]],
                                Callable[[np.ndarray, float], Score]]:
    """``@task("directed")`` on ``f(trajectory, target_angle) -> parts``: registers it as
    built-in task ``name``."""
    def add(fn: Callable[[np.ndarray, float], Score]) -> Callable[[np.ndarray, float], Score]:
        TASKS.register(name)(Task(name, fn, builtin(name)))
        return fn
    return add


@task("directed")
def _directed(trajectory: np.ndarray, target_angle: float) -> Score:
    parts = directed_locomotion(trajectory[:, :2], target_angle).to_dict()
    return {k: parts[k] for k in ("fitness", "delta", "e1", "e2", "e3")}


@task("distance")
def _distance(trajectory: np.ndarray, target_angle: float) -> Score:
    return {"fitness": float(np.hypot(*(trajectory[-1, :2] - trajectory[0, :2])))}


def check_task_name(name: str) -> None:
    TASKS.check(name)


def resolve_task(name: str) -> Task:
    """The task a name means; one line if it is unknown or its code does not load."""
    if (known := TASKS.get(name)) is not None:
        return known
    try:
        fn, source = TASKS.resolve(name)
    except InputError as e:
        raise TaskError(str(e)) from None
    try:  # before any trial runs, not after the first one failed
        inspect.signature(fn).bind(None)
    except TypeError as e:
        raise TaskError(f"task {name} cannot be called as {name.partition(':')[2]}"
                        f"(trajectory): {e}") from None
    except ValueError:  # no signature to read (a builtin): found at the first call
        pass
    return Task(name, lambda trajectory, _angle: fn(trajectory.copy()), source)


def checked_score(value: Any, name: str) -> Score:
    """A task's result as {"fitness": ..., part: ...} of finite floats, or TaskError."""
    parts = value if isinstance(value, dict) else {"fitness": value}
    if "fitness" not in parts:
        raise TaskError(f"task {name} returned a dict without 'fitness' ({sorted(parts)})")
    out: Score = {}
    for key, v in parts.items():
        if key in SUMMARY_KEYS and key != "fitness":
            raise TaskError(f"task {name} returned a part named {key!r}, which is tol's own "
                            f"measurement: name it otherwise")
        if isinstance(v, bool) or not isinstance(v, Real | np.floating | np.integer):
            raise TaskError(f"task {name} returned {key} = {v!r}, not a finite number")
        try:
            f = float(v)
        except OverflowError:  # an integer beyond any float
            f = math.inf
        if not abs(f) <= MAX_FITNESS:
            raise TaskError(f"task {name} returned {key} = {v!r}, not a finite number of at "
                            f"most {MAX_FITNESS:g} in size")
        out[str(key)] = f
    return out
