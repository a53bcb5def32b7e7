"""Scenario runs in the database, with their trajectories, and the stored learning runs
whose controllers they test."""

from __future__ import annotations

import numpy as np

from tol.body.layout import Body, build_body
from tol.brain.brains import resolve_brain
from tol.brain.registry import DEFAULT_BRAIN
from tol.brain.weights import load_weights
from tol.core.errors import InputError
from tol.db.models import ScenarioRun
from tol.db.rows import stored_id
from tol.db.session import Database, open_database
from tol.genome.io import genome_facts, load_genome
from tol.learn.store import load_run
from tol.scenario.config import Settings
from tol.scenario.run import Repetition, Robot


def stored_robot(db: Database, body: Body, learning_run: int) -> Robot:
    """``body`` with the best weights that a stored learning run found."""
    if not stored_id(learning_run):
        raise InputError(f"there is no learning run {learning_run} in {db.url}")
    stored, _, cfg, _ = load_run(db, learning_run)
    if stored.best_weights is None:
        raise InputError(f"learning run {learning_run} has no weights yet")
    brain = cfg.learning.trial.brain
    n = resolve_brain(brain).n_params(body)
    if len(stored.best_weights) != n:
        raise InputError(f"learning run {learning_run} learned {len(stored.best_weights)} "
                         f"weights, but {body.name}'s brain takes {n}")
    return Robot(body, np.array(stored.best_weights), brain)


def named_robot(genome: str, weights: str | None = None, db_url: str | None = None,
                learning_run: int | None = None) -> Robot:
    """The robot a genome (a file or a shipped name) and its controller name: the weights
    of a controller file (the paper's CPG), else the best that a stored learning run of
    the database found."""
    body = build_body(load_genome(genome))
    if weights is not None:
        return Robot(body, load_weights(weights, resolve_brain(DEFAULT_BRAIN).n_params(body)))
    return stored_robot(open_database(db_url, create=False), body, learning_run)


def scenario_robots(scenario: str, genome: str, weights: str | None = None,
                    db_url: str | None = None, learning_run: int | None = None,
                    follower: str | None = None, follower_weights: str | None = None
                    ) -> list[Robot]:
    """The robots a scenario runs: the robot :func:`named_robot` names, and in the
    double scenario a follower, a genome (the robot's unless named) with the weights of
    its own controller file, else the robot's twin."""
    robot = named_robot(genome, weights, db_url, learning_run)
    if scenario != "double":
        return [robot]
    if follower is None and follower_weights is None:
        return [robot, robot]
    if follower_weights is None:
        raise InputError("--follower needs --follower-weights")
    return [robot, named_robot(follower or genome, follower_weights)]


def store_repetition(db: Database, settings: Settings, robot: Robot, rep: Repetition,
                     learning_run: int | None = None) -> int:
    with db.session() as s:
        row = ScenarioRun(
            scenario=settings.scenario, robot=robot.body.name,
            genome_id=db.genome_id(s, genome_facts(robot.body.genome)),
            learning_run_id=learning_run,
            weights=[float(v) for v in robot.weights], sensing=settings.sensing,
            settings=settings.to_dict(), repetition=rep.index, metrics=rep.metrics,
            trajectories={"times": rep.times.tolist(),
                          "robots": [t.tolist() for t in rep.robots],
                          "target": rep.target.tolist()})
        s.add(row)
        s.commit()
        return row.id
