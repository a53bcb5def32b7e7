"""Storage: every individual, learning run and trial, in SQLite (or any SQLAlchemy URL).

The records know no robot: the schema, sessions, migrations, leases, the export and
generic row helpers. The questions researchers ask of them (summaries, lineages, the
best) are :mod:`tol.lab.analysis`'s."""

from tol.core.lazy import exports

_EXPORTS = {**{name: "tol.db.models" for name in (
    "Base", "Experiment", "GenomeRecord", "Individual", "LearningRun", "PopulationMember",
    "ScenarioRun", "TrialRecord")},
    **{name: "tol.db.session" for name in ("DEFAULT_URL", "Database", "open_database")}}
__all__ = sorted(_EXPORTS)
__getattr__ = exports("tol.db", _EXPORTS)
