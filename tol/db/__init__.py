"""Storage: every individual, learning run and trial, in SQLite (or any SQLAlchemy URL)."""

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
from tol.db.queries import best, lineage, summary
from tol.db.session import DEFAULT_URL, Database, open_database

__all__ = ["DEFAULT_URL", "Base", "Database", "Experiment", "GenomeRecord", "Individual",
           "LearningRun", "PopulationMember", "ScenarioRun", "TrialRecord", "best", "lineage",
           "open_database", "summary"]
