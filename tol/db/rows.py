"""Generic questions of the stored rows: whether a number can be a row's id, which
experiment is meant, an individual by key or id, the versions runs recorded.
"""

from __future__ import annotations

import re
from typing import Any

from sqlalchemy import func, select

from tol.core.errors import InputError
from tol.core.settings import MAX_INTEGER
from tol.db.models import (
    Experiment,
    Individual,
    LearningRun,
)
from tol.db.session import Database


def stored_id(value: int) -> bool:
    """Whether ``value`` can be the id of a stored row: SQL integers are 64-bit, and SQLite
    cannot even look for a larger one."""
    return isinstance(value, int) and not isinstance(value, bool) and (
        -MAX_INTEGER <= value <= MAX_INTEGER)


def experiment_id(db: Database, experiment: int | None = None) -> int:
    """The given experiment, or the latest one."""
    with db.session() as s:
        if experiment is not None:
            if not stored_id(experiment) or s.get(Experiment, experiment) is None:
                raise InputError(f"there is no experiment {experiment} in {db.url}")
            return experiment
        latest = s.scalar(select(func.max(Experiment.id)))
    if latest is None:
        raise InputError(f"{db.url} holds no evolution experiment")
    return latest


def find_individual(db: Database, ref: str, experiment: int | None = None) -> Individual:
    """An individual by database id or by key ("g3-i2", in the latest experiment)."""
    with db.session() as s:
        if re.fullmatch(r"[0-9]+", ref):  # ASCII digits: "²" is a digit to str.isdigit
            number = int(ref) if len(ref) <= len(str(MAX_INTEGER)) else None
            ind = s.get(Individual, number) if number is not None and stored_id(number) else None
        else:
            ind = s.scalars(select(Individual).where(
                Individual.key == ref,
                Individual.experiment_id == experiment_id(db, experiment))).first()
        if ind is None:
            raise InputError(f"there is no individual {ref!r} in {db.url}")
        return ind


def stored_versions(db: Database, kind: type[Experiment] | type[LearningRun],
                    ids: list[int]) -> list[list[dict[str, Any] | None]]:
    """The package versions (tol's commit among them) each of these experiments or
    learning runs recorded: what it was made with and, for a learning run, what each
    later start ran under, since a run resumed in another session may run other code
    ([None] where it predates the record)."""
    with db.session() as s:
        if kind is not LearningRun:
            return [[v] for v in s.scalars(select(kind.versions).where(kind.id.in_(ids)))]
        rows = s.execute(select(LearningRun.versions, LearningRun.starts)
                         .where(LearningRun.id.in_(ids))).all()
    return [[made, *(start["versions"] for start in starts or () if "versions" in start)]
            for made, starts in rows]
