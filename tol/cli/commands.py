"""Every command: its name, the module that builds its options, and its line of help.

``tol --help`` lists the commands from this table alone, and ``tol CMD`` loads only the
module of CMD (and the library it needs), so that asking for help does not load the
physics, the database or the learners."""

from __future__ import annotations

COMMANDS = {
    "body": ("tol.cli.body", "inspect, convert, export and picture genomes"),
    "simulate": ("tol.cli.trial", "run one trial and print its fitness"),
    "render": ("tol.cli.trial", "write a video of one trial, or its gait in a picture"),
    "view": ("tol.cli.view", "watch a trial in 3-D: MuJoCo's viewer, or a page for any "
                             "browser"),
    "learn": ("tol.cli.learn", "learn a controller with a learner of tol's or your own, "
                               "storing every trial"),
    "compare": ("tol.cli.compare", "compare learners over robots and seeds"),
    "evolve": ("tol.cli.evolve", "run an evolution experiment (the main job)"),
    "study": ("tol.cli.study", "run experiment files over seeds and compare them"),
    "config": ("tol.cli.config", "print a file resolved, or the template of one"),
    "db": ("tol.cli.db", "query a lineage database"),
    "report": ("tol.cli.report", "an experiment as a web page (index.html and its files)"),
    "scenario": ("tol.cli.scenario", "the paper's test scenarios for a learned controller"),
    "vision": ("tol.cli.vision", "train and evaluate the robot camera's detectors"),
    "bench": ("tol.cli.bench", "measure trial speed and physics fidelity"),
}


def help_of(name: str) -> str:
    """A command's line of help, as ``tol --help`` lists it."""
    return COMMANDS[name][1]
