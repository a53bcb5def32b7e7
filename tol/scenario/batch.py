"""A scenario batch: every repetition of a test, stored as it ends, summarised and drawn.

This is what ``tol scenario`` does, as one function, so that a notebook or a script can
run the paper's tests and get the same records, figure and summary as the command.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

from tol.core.progress import clock
from tol.core.text import counted
from tol.db.session import Database
from tol.execution.grid import Job, run_grid
from tol.scenario.config import Settings
from tol.scenario.plot import draw, title
from tol.scenario.run import Repetition, Robot, run_repetition, summarise
from tol.scenario.store import store_repetition

# What a line about a repetition or a summary shows, in this order, when present.
BRIEF_KEYS = ("reached", "reached_fraction", "time_to_reach", "time_to_reach_mean",
              "final_distance", "final_distance_mean", "mean_distance", "mean_distance_mean",
              "max_distance", "follower_mean_distance", "follower_mean_distance_mean",
              "follower_max_distance")


def brief(metrics: dict[str, Any]) -> str:
    """The metrics worth a line of text (a repetition's, or a summary of them)."""
    parts = []
    for k in BRIEF_KEYS:
        if k in metrics and metrics[k] is not None:
            v = metrics[k]
            parts.append(f"{k} {v:.2f}" if isinstance(v, float) else f"{k} {v}")
    return ", ".join(parts)


PROBES = (1.0, 3.0)  # simulated seconds of the two short repetitions the first estimate times
LONG = 60.0  # simulated seconds of repetitions from which a batch is worth that estimate


def first_estimate(settings: Settings, robots: list[Robot], reps: int) -> str:
    """Before the first repetition: two short ones timed here (after one that warms up),
    which give the set-up (the model, the camera) and the time per simulated second
    (physics and camera frames), for every repetition at its whole duration, one after
    another."""
    took = []
    for seconds in (PROBES[0], *PROBES):  # the first run pays the process's one-time set-up
        start = time.perf_counter()
        run_repetition(replace(settings, duration=seconds), robots, 0)
        took.append(time.perf_counter() - start)
    took = took[1:]
    rate = (took[1] - took[0]) / (PROBES[1] - PROBES[0])
    if rate <= 0:  # the machine's noise exceeds the difference: all of the longer one is rate
        rate = took[1] / PROBES[1]
    each = max(took[0] - rate * PROBES[0], 0.0) + rate * settings.duration
    return (f"about {clock(each * reps)} for {counted(reps, 'repetition')} of "
            f"{settings.duration:g} s, one after another ({each:.2f} s each, from "
            f"repetitions of {PROBES[0]:g} and {PROBES[1]:g} s timed here just now)")


def run_batch(db: Database, settings: list[Settings], robots: list[Robot],
              learning_run: int | None = None, plot: str | Path | None = None,
              video: str | Path | None = None,
              log: Callable[[str], None] = lambda message: None,
              view: str | Path | None = None) -> dict[str, Any]:
    """Run ``settings`` (one scenario and sensing; a fixed target: one per side) with
    ``robots`` ([the robot] or, for "double", [robot A, robot B]).

    Each repetition is stored as it ends, so an interrupted batch keeps what it ran; one
    that fails is logged and the others go on (:mod:`tol.execution.grid`).
    ``plot`` draws the paper's figure, ``video`` films the first repetition and ``view``
    writes its 3-D replay page (:mod:`tol.view`). Returns,
    per group (the target's side, or the scenario's name), the settings, each
    repetition's metrics and their summary.
    """
    scenario, sensing = settings[0].scenario, settings[0].sensing
    names = [r.body.name for r in robots]
    result: dict[str, Any] = {"scenario": scenario, "robot": names[0], "sensing": sensing,
                              "robots": names, "groups": {}}

    def side(s: Settings) -> str:
        return s.target if scenario == "fixed" else ""

    jobs = [Job(" ".join(w for w in (scenario, side(s), f"repetition {i}") if w), (s, i))
            for s in settings for i in range(s.reps)]

    viewed = []

    def work(task: tuple[Settings, int]) -> Repetition:
        s, i = task
        first = s is settings[0] and i == 0
        rep = run_repetition(s, robots, i, video=str(video) if video and first else None,
                             view=str(view) if view and first else None)
        if view and first:
            viewed.append(str(view))
        store_repetition(db, s, robots[0], rep, learning_run)
        return rep

    if len(jobs) * settings[0].duration >= LONG:
        log("estimate: " + first_estimate(settings[0], robots, len(jobs)))
    ended = run_grid(jobs, work, log, "repetitions", describe=lambda rep: brief(rep.metrics))
    groups: dict[str, list[Repetition]] = {}
    for s in settings:
        label = side(s)
        reps = sorted((rep for job, rep in ended if job.task[0] is s), key=lambda r: r.index)
        groups[label] = reps
        result["groups"][label or scenario] = {
            "settings": s.to_dict(), "repetitions": [r.metrics for r in reps],
            "summary": summarise(reps)}
    if plot:
        draw(plot, scenario, title(scenario, names, sensing), groups, settings[0].reach)
        result["plot"] = str(plot)
    if video:
        result["video"] = str(video)
    if viewed:  # the first repetition ran to its end: its page is written
        result["view"] = viewed[0]
    return result
