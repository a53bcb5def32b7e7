"""Storage: every individual, learning run and trial, in SQLite (or any SQLAlchemy URL).

The records know no robot: the schema, sessions, migrations, leases, the export and
generic row helpers. The questions researchers ask of them (summaries, lineages, the
best) are :mod:`tol.lab.analysis`'s."""

from tol.db.models import (
    Base,
    Experiment,
    GenomeRecord,
    Individual,
    LearningRun,
    PopulationMember,
    ScenarioRun,
    TrialRecord,
)
from tol.db.session import DEFAULT_URL, Database, open_database

__all__ = ["DEFAULT_URL", "Base", "Database", "Experiment", "GenomeRecord", "Individual",
           "LearningRun", "PopulationMember", "ScenarioRun", "TrialRecord", "open_database"]
