"""Scenario runs in the database, with their trajectories."""

from __future__ import annotations

from tol.db.models import ScenarioRun
from tol.db.session import Database
from tol.scenario.run import Controller, Repetition, Settings


def store_repetition(db: Database, settings: Settings, robot: Controller, rep: Repetition,
                     learning_run: int | None = None) -> int:
    with db.session() as s:
        row = ScenarioRun(
            scenario=settings.scenario, robot=robot.body.name,
            genome_id=db.genome_id(s, robot.body.genome), learning_run_id=learning_run,
            weights=[float(v) for v in robot.weights], sensing=settings.sensing,
            settings=settings.to_dict(), repetition=rep.index, metrics=rep.metrics,
            trajectories={"times": rep.times.tolist(),
                          "robots": [t.tolist() for t in rep.robots],
                          "target": rep.target.tolist()})
        s.add(row)
        s.commit()
        return row.id
