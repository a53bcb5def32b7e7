"""Tasks: what a trial is worth, chosen by ``[world] task``.

A task scores a trial from its :class:`TrialRecord`: the core's path (an (n, 3) array
in metres in the robot's starting frame: the start at the origin, x East, y North, z
up; the robot faces North at the start), its orientation and heading, sampled at the
controller's rate with t = 0 first, and, for a task that asks, every hinge's angle,
speed, target and servo torque. It returns the fitness and its named parts. Built-in:

- ``"directed"`` (the paper's, the default): directed locomotion towards
  ``world.target_angle`` (:func:`tol.trial.fitness.directed_locomotion`); its parts are
  ``delta``, ``e1``, ``e2`` and ``e3``.
- ``"distance"``: the straight-line distance in the ground plane between the first and
  the last position, whatever the direction (the fitness equals ``displacement``).
- ``"efficient"``: that distance per energy, metres / (1 J + the servos' work); its part
  is ``energy`` (J).

A task of the user's own is ``task = "module:function"``: ``function(trajectory)`` given
the core's path, or ``function(trial)`` given the whole record when the function says
``function.takes_record = True`` (the hinges) or ``function.takes_contacts = True`` (the
ground contacts, which add sensors to the model); it returns a number, or a dict with
``fitness`` and other named numbers, all finite and at most :data:`MAX_FITNESS` in size. What every
trial has whatever the task (``displacement``, ``path_length``, ``final_position``, ...:
the :data:`~tol.trial.result.SUMMARY_KEYS`) is measured by the trial itself, so no part
may take one of those names. The hinges' record comes from the states the C rollout
keeps anyway: a task that asks for it costs no simulation time, and one that does not
costs nothing for it.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable
from dataclasses import dataclass
from numbers import Real
from typing import Any

import numpy as np

from tol.core.errors import InputError
from tol.core.provenance import Source, builtin
from tol.core.registry import call_user
from tol.trial.fitness import directed_locomotion
from tol.trial.registry import TASKS
from tol.trial.result import SUMMARY_KEYS

Score = dict[str, float]  # "fitness" and the task's other parts
# The largest size of a fitness or part: BO's GP squares fitness values, and a square
# beyond the float range (1.8e308) would break its surrogate.
MAX_FITNESS = 1e150


class TaskError(InputError):
    """A task that returned something other than finite numbers (or raised)."""


@dataclass(frozen=True)
class TrialRecord:
    """What a trial recorded, as a task sees it; every array has one row per sample, at
    the controller's rate with t = 0 first.

    Always: ``times`` (T,) s; ``position`` (T, 3) m, the core in the robot's starting
    frame (the start at the origin, x East, y North, z up); ``orientation`` (T, 4) the
    core's quaternion (w, x, y, z) in the world; ``heading`` (T,) rad, the direction the
    camera faces, counter-clockwise from East; ``target_angle`` the world's, degrees.
    For a task that asks (``takes_record``), in open-loop trials: per hinge in
    ``body.joints`` order, ``joints`` (T, n) rad, ``joint_velocities`` (T, n) rad/s,
    ``targets`` (T, n) rad, the servo target in effect, and ``forces`` (T, n) N m, the
    servo's torque as MuJoCo computes it from the state and the target (gain, bias and
    force range); None otherwise. They come from the state the C rollout records anyway,
    so asking costs no simulation time.
    For a task that asks for the ground (``takes_contacts``), in open-loop trials: per
    module (``modules``, genome ids, in the order of the body's boxes) ``contacts`` (T, m),
    the number of points where it touches the ground (the floor or the terrain), and
    ``ground_forces`` (T, m, 3) N, the ground's net force on it in the world frame (z
    positive where it bears weight), from MuJoCo contact sensors that the model gets only
    then (they change no physics).
    """

    times: np.ndarray
    position: np.ndarray
    orientation: np.ndarray
    heading: np.ndarray
    target_angle: float
    joints: np.ndarray | None = None
    joint_velocities: np.ndarray | None = None
    targets: np.ndarray | None = None
    forces: np.ndarray | None = None
    modules: tuple[str, ...] | None = None
    contacts: np.ndarray | None = None
    ground_forces: np.ndarray | None = None

    @property
    def trajectory(self) -> np.ndarray:
        """The core's positions, (T, 3): what a task of ``f(trajectory)`` is given."""
        return self.position


@dataclass(frozen=True)
class Task:
    """A task ready to score trials, and the code it comes from."""

    name: str
    score: Callable[[TrialRecord], Any]  # the record -> a number or parts
    source: Source
    takes_record: bool = False  # it needs the hinges' record (joints, forces)
    takes_contacts: bool = False  # it needs the ground contacts (sensors in the model)

    def __call__(self, record: TrialRecord) -> Score:
        """The fitness and parts, checked; raises :class:`TaskError` naming the task."""
        if self.takes_record and record.joints is None:
            raise TaskError(f"task {self.name} needs the hinges' record, which only "
                            "open-loop trials keep")
        if self.takes_contacts and record.contacts is None:
            raise TaskError(f"task {self.name} needs the ground contacts, which only "
                            "open-loop trials keep")
        value = self.score(record) if self.source.module is None else \
            call_user(f"task {self.name}", self.score, record, error=TaskError)
        return checked_score(value, self.name)


def task(takes_record: bool = False, takes_contacts: bool = False
         ) -> Callable[[Callable[[TrialRecord], Score]], Task]:
    """``@task()`` on ``f(record) -> parts``: built-in task ``f.__name__``, declared on
    :data:`tol.trial.registry.TASKS` (``takes_record``: it needs the hinges' record;
    ``takes_contacts``: the ground contacts)."""
    def make(fn: Callable[[TrialRecord], Score]) -> Task:
        return Task(fn.__name__, fn, builtin(fn.__name__), takes_record, takes_contacts)
    return make


@task()
def directed(record: TrialRecord) -> Score:
    parts = directed_locomotion(record.position[:, :2], record.target_angle).to_dict()
    return {k: parts[k] for k in ("fitness", "delta", "e1", "e2", "e3")}


@task()
def distance(record: TrialRecord) -> Score:
    return {"fitness": _displacement(record)}


@task(takes_record=True)
def efficient(record: TrialRecord) -> Score:
    """Distance per energy: metres moved / (1 J + the servos' work), the work summed over
    the samples as |torque x joint speed| x the sample period."""
    dt = float(np.mean(np.diff(record.times))) if len(record.times) > 1 else 0.0
    energy = float(np.abs(record.forces * record.joint_velocities).sum() * dt)
    return {"fitness": _displacement(record) / (1.0 + energy), "energy": energy}


def _displacement(record: TrialRecord) -> float:
    return float(np.hypot(*(record.position[-1, :2] - record.position[0, :2])))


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
    hinges = getattr(fn, "takes_record", False) is True
    ground = getattr(fn, "takes_contacts", False) is True
    if hinges or ground:
        return Task(name, fn, source, takes_record=hinges, takes_contacts=ground)
    return Task(name, lambda record: fn(record.trajectory.copy()), source)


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
