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
returns a number, or a dict with ``fitness`` and other named numbers, all finite. What
every trial has whatever the task (``displacement``, ``path_length``,
``final_position``) is measured by the trial itself.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from numbers import Real
from typing import Any

import numpy as np

from tol.errors import InputError
from tol.plugins import Source, builtin, check_name, is_user_name, load_user
from tol.trial.fitness import directed_locomotion

Score = dict[str, float]  # "fitness" and the task's other parts


class TaskError(InputError):
    """A task that returned something other than finite numbers (or raised)."""


def _directed(trajectory: np.ndarray, target_angle: float) -> Score:
    parts = directed_locomotion(trajectory[:, :2], target_angle).to_dict()
    return {k: parts[k] for k in ("fitness", "delta", "e1", "e2", "e3")}


def _distance(trajectory: np.ndarray, target_angle: float) -> Score:
    return {"fitness": float(np.hypot(*(trajectory[-1, :2] - trajectory[0, :2])))}


@dataclass(frozen=True)
class Task:
    """A task ready to score trajectories, and the code it comes from."""

    name: str
    score: Callable[[np.ndarray, float], Score]  # (trajectory, target angle) -> parts
    source: Source

    def __call__(self, trajectory: np.ndarray, target_angle: float) -> Score:
        """The fitness and parts, checked; raises :class:`TaskError` naming the task."""
        try:
            value = self.score(trajectory, target_angle)
        except Exception as e:  # a user's task: whatever it raises fails the trial
            raise TaskError(f"task {self.name} raised {type(e).__name__}: {e}") from None
        return checked_score(value, self.name)


TASKS: dict[str, Task] = {t.name: t for t in (
    Task("directed", _directed, builtin("directed")),
    Task("distance", _distance, builtin("distance")),
)}


def check_task_name(name: str) -> None:
    check_name(name, "task", tuple(TASKS))


def resolve_task(name: str) -> Task:
    """The task a name means; one line if it is unknown or its code does not load."""
    check_task_name(name)
    if not is_user_name(name):
        return TASKS[name]
    fn, source = load_user(name, "task")
    if not callable(fn):
        raise TaskError(f"task {name}: {source.module}.{name.partition(':')[2]} is not a "
                        "function")
    return Task(name, lambda trajectory, _angle: fn(trajectory.copy()), source)


def checked_score(value: Any, name: str) -> Score:
    """A task's result as {"fitness": ..., part: ...} of finite floats, or TaskError."""
    parts = value if isinstance(value, dict) else {"fitness": value}
    if "fitness" not in parts:
        raise TaskError(f"task {name} returned a dict without 'fitness' ({sorted(parts)})")
    out: Score = {}
    for key, v in parts.items():
        if isinstance(v, bool) or not isinstance(v, Real | np.floating | np.integer) \
                or not math.isfinite(float(v)):
            raise TaskError(f"task {name} returned {key} = {v!r}, not a finite number")
        out[str(key)] = float(v)
    return out
