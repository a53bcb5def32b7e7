"""A learning run taken to its budget as ``tol learn`` takes it: opened or resumed,
learned with a progress line, its best controller written as a replay file."""

from __future__ import annotations

from tol.core.progress import Progress
from tol.core.writing import writable_output
from tol.genome.io import load_genome
from tol.learn.config import RunConfig
from tol.learn.replay_file import export_run
from tol.learn.store import open_run, run_to_budget


class RunInterrupted(KeyboardInterrupt):
    """A learning run stopped (Ctrl-C, SIGTERM) with its trials so far stored: ``run_id``
    resumes it."""

    def __init__(self, run_id: int) -> None:
        super().__init__(run_id)
        self.run_id = run_id


def learn_to_budget(url: str | None, genome: str | None, cfg: RunConfig | None,
                    resume: int | None = None, workers: int = 1, exact: bool = False,
                    output: str | None = None, command: str | None = None,
                    quiet: bool = False) -> tuple[int, dict, bool]:
    """What ``tol learn`` does: open the run (:func:`open_run`: a new one of the genome
    file or shipped name ``genome`` with ``cfg``, or the stored run ``resume``), learn it
    to its budget with a progress line (none if ``quiet``), and with ``output`` write its
    best controller as a replay file, checked writable before any trial (``command``, what
    made it, is recorded there). Returns the run's id, its summary and whether anything had
    to run; a stop raises :class:`RunInterrupted`."""
    if output is not None:
        writable_output(output)
    db, run_id, graph, cfg = open_run(url, load_genome(genome) if genome else None, cfg,
                                      resume)
    progress = Progress(cfg.learning.budget, f"{cfg.learning.learner} "
                        f"{graph.graph.get('name', 'robot')} run {run_id}", enabled=not quiet)
    try:
        summary, ran = run_to_budget(db, run_id, workers, progress, exact)
    except KeyboardInterrupt:
        raise RunInterrupted(run_id) from None
    finally:
        progress.close()
    if output is not None:
        export_run(db, run_id, output, command=command)
    return run_id, summary, ran
