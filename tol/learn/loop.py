"""A learning run: a learner asks, the trials answer, every batch goes to a sink.

The loop does not know about databases: each finished batch is handed to ``sink``
(the command line writes it to SQLite at once; an evolution worker keeps it and the
main process writes it). A run is resumed by passing the stored trials as
``history``: they are replayed through the learner (see :func:`tol.learn.base.replay`)
and the run continues from where it stopped, with no trial run twice.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from tol.body.layout import Body
from tol.brain.brains import resolve_brain
from tol.core.progress import Progress
from tol.learn.base import Learner, ReplayMismatch, replay
from tol.learn.config import RunConfig
from tol.learn.registry import check_options, resolve
from tol.trial.evaluate import Evaluator
from tol.trial.result import TrialResult
from tol.trial.task import TaskError


def make_learner(run: RunConfig, dim: int, record: dict[str, Any] | None = None,
                 initial: np.ndarray | None = None) -> Learner:
    """The run's learner, found by name; ``record`` is what a stored run's learner
    recorded (the BEA's switch point), so that a resume replays it."""
    return resolve(run.learning.learner).build(dim, run.seed, run.learning.tables(),
                                               run.learning.own_options(), initial, record)


def check_buildable(body: Body, run: RunConfig) -> None:
    """The run's parts load and its learner builds for this body (one line if not), before
    anything is stored or simulated."""
    resolved = resolve(run.learning.learner)
    check_options(resolved, run.learning.own_options())
    run.world.check_parts()
    dim = resolve_brain(run.learning.trial.brain).n_params(body)
    if dim:
        resolved.build(dim, run.seed, run.learning.tables(), run.learning.own_options())


def learner_record(opt: Learner | None) -> dict[str, Any]:
    """What a learner records beyond the shared fields (stored with the run)."""
    record = getattr(opt, "record", None)
    return dict(record()) if callable(record) else {}


@dataclass
class TrialRow:
    """One evaluation as the learner saw it."""

    index: int
    phase: str
    params: np.ndarray
    result: TrialResult | None  # None when the row came from storage
    fitness: float
    wall_learner_seconds: float = 0.0


@dataclass
class Outcome:
    best_fitness: float
    best_weights: np.ndarray
    evaluations: int
    wall_seconds: float
    learner_seconds: float
    simulation_seconds: float
    record: dict[str, Any]  # what the learner records of itself (the BEA's switch point)


def learn(body: Body, run: RunConfig, *, workers: int = 1,
          history: Sequence[tuple[np.ndarray, float]] = (),
          record: dict[str, Any] | None = None,
          initial: np.ndarray | None = None,
          sink: Callable[[list[TrialRow], Learner], None] | None = None,
          progress: Progress | None = None, evaluator: Evaluator | None = None,
          spent: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> Outcome:
    """Run (or continue) a learning run of ``run.learning.budget`` evaluations.

    ``history`` = stored (params, fitness) in index order; ``record`` = what the stored
    run's learner recorded of itself; ``spent`` = the stored run's
    (wall, learner, simulation) seconds, so that resumed runs report their total cost.
    """
    start = time.perf_counter()
    budget = run.learning.budget
    ev = evaluator or Evaluator(body, run.learning.trial, threads=workers, world=run.world)
    dim = ev.n_params
    opt_seconds, sim_seconds = spent[1], spent[2]
    if dim == 0:
        return _nothing_to_learn(ev, history, sink, start, spent)
    opt = make_learner(run, dim, record, initial)
    xs = np.array([h[0] for h in history], dtype=float).reshape(len(history), dim)
    ys = np.array([h[1] for h in history], dtype=float)
    best = float(ys.max()) if len(ys) else -np.inf
    t = time.perf_counter()
    done, cut = replay(opt, xs, ys)
    opt_seconds += time.perf_counter() - t
    pending = list(zip(xs[done:], ys[done:], strict=True))  # the start of a cut batch
    n = len(history)
    while n < budget:
        t = time.perf_counter()
        phase = opt.phase
        batch = (opt.ask() if cut is None else cut)[: budget - (n - len(pending))]
        cut = None
        asked = time.perf_counter() - t
        known = pending[: len(batch)]
        for (px, _), bx in zip(known, batch, strict=False):
            if not np.allclose(px, bx, rtol=0, atol=1e-9):
                raise ReplayMismatch("stored trials do not match the learner's batch: the "
                                     "seed or the configuration differ from the run's")
        pending = pending[len(known):]
        t = time.perf_counter()
        fresh = batch[len(known):]
        seeds = run.world.trial_seeds(run.seed, n, len(fresh))  # None: the world's own
        results = ev.evaluate(fresh, terrain_seeds=seeds) if len(fresh) else []
        sim_wall = time.perf_counter() - t
        sim_seconds += sim_wall
        values = np.array([p[1] for p in known] + [r.value for r in results])
        per_trial_sim = np.array([0.0] * len(known) + [r.wall_seconds for r in results])
        t = time.perf_counter()
        opt.tell(batch, values, sim_seconds=per_trial_sim)
        told = time.perf_counter() - t
        opt_seconds += asked + told
        share = (asked + told) / len(batch)
        rows = [TrialRow(n + i, phase, batch[len(known) + i], r, r.value, share)
                for i, r in enumerate(results)]
        n += len(results)
        best = max([best, *(r.value for r in results)])
        if sink is not None and rows:
            sink(rows, opt)
        broken = next((r for r in results if r.task_failed), None)
        if broken is not None:  # stored as failed above; the run fails naming the task
            raise TaskError(broken.failure)
        if progress is not None:
            progress.update(n, f"{phase} best {best:.3f}")
    best_x, best_y = opt.best()
    wall = spent[0] + time.perf_counter() - start
    return Outcome(best_y, best_x, n, wall, opt_seconds, sim_seconds, learner_record(opt))


def _nothing_to_learn(ev: Evaluator, history, sink, start: float,
                      spent: tuple[float, float, float]) -> Outcome:
    """A body without hinges has no weights: one trial says how it fares."""
    empty = np.zeros(0)
    if history:
        value = float(history[0][1])
        sim = spent[2]
    else:
        t = time.perf_counter()
        (r,) = ev.evaluate(empty[None, :])
        sim = time.perf_counter() - t
        value = r.value
        if sink is not None:
            sink([TrialRow(0, "none", empty, r, r.value)], None)
    return Outcome(value, empty, 1, spent[0] + time.perf_counter() - start, 0.0, sim, {})
