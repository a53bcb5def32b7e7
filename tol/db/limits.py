"""What every back end stores alike, checked before anything is written.

SQLite keeps a string of any length in a ``VARCHAR(255)`` column and JSON holding NaN;
PostgreSQL refuses both (``StringDataRightTruncation``, ``invalid input syntax for type
json``). So that what passes tol's checks stores on both, every row a session is about to
write is checked against the stricter rule and refused in one line naming the column.
"""

from __future__ import annotations

import json
from typing import Any

from sqlalchemy import JSON, Column, String, Table, event, inspect
from sqlalchemy.orm import Session, sessionmaker

from tol.core.errors import InputError

SHOWN = 40  # characters of a refused value the message shows


def check_rows(session: Session, *_: Any) -> None:
    """Every new or changed row fits every back end (one line naming the column if not)."""
    for row in (*session.new, *session.dirty):
        mapper = inspect(row).mapper
        for attr in mapper.column_attrs:
            check_value(mapper.local_table, attr.columns[0], getattr(row, attr.key, None))


def check_values(table: Table, values: dict[str, Any]) -> None:
    """The values of a row inserted without the ORM (an upsert) fit every back end."""
    for name, value in values.items():
        check_value(table, table.columns[name], value)


def check_value(table: Table, column: Column, value: Any) -> None:
    if value is None:
        return
    where = f"{table.name}.{column.name}"
    if isinstance(column.type, String) and column.type.length is not None \
            and isinstance(value, str) and len(value) > column.type.length:
        raise InputError(f"{where}: {len(value)} characters ({value[:SHOWN]!r}...), more "
                         f"than the {column.type.length} a database keeps")
    if isinstance(column.type, JSON):
        try:
            json.dumps(value, allow_nan=False)
        except ValueError:
            raise InputError(f"{where}: holds NaN or infinity, which JSON cannot store") \
                from None


def checked_sessions(maker: sessionmaker) -> sessionmaker:
    """A session factory whose sessions check every row before writing it."""
    event.listen(maker, "before_flush", check_rows)
    return maker
