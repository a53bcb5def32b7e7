"""Every table of a database as files, for pandas, polars or a spreadsheet.

One file per table (``TABLE.csv`` or ``TABLE.parquet``), read in chunks so that a
million-trial database does not have to fit in memory. JSON columns (configurations,
genomes) are JSON text; in Parquet a column whose values are all lists of numbers (a
trial's parameters, learned weights) is a list column instead. The set of files appears
whole or not at all.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, get_args

from tol.core.errors import InputError
from tol.core.writing import atomic_folder

if TYPE_CHECKING:  # SQLAlchemy loads when a table is written: the formats are in --help
    from sqlalchemy import Table

    from tol.db.session import Database

Format = Literal["csv", "parquet"]
FORMATS: tuple[str, ...] = get_args(Format)
CHUNK = 50_000  # rows per read (and per Parquet row group)


def export_tables(db: Database, fmt: Format, folder: str | Path) -> dict[str, int]:
    """Write every table of ``db`` to ``folder``; returns the rows written per table."""
    if fmt == "parquet":
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            raise InputError("parquet needs pyarrow: pip install 'tol[parquet]'") from None
    from tol.db.models import Base

    counts: dict[str, int] = {}
    with atomic_folder(folder) as tmp:
        for table in Base.metadata.sorted_tables:
            path = tmp / f"{table.name}.{fmt}"
            write = _write_csv if fmt == "csv" else _write_parquet
            counts[table.name] = write(table, _chunks(db, table), path)
    return counts


def _chunks(db: Database, table: Table) -> Iterator[list[dict[str, Any]]]:
    from sqlalchemy import select

    order = list(table.primary_key.columns)
    with db.engine.connect() as con:
        result = con.execution_options(stream_results=True).execute(
            select(table).order_by(*order))
        while rows := result.mappings().fetchmany(CHUNK):
            yield [dict(r) for r in rows]


def _json_columns(table: Table) -> set[str]:
    from sqlalchemy import JSON

    return {c.name for c in table.columns if isinstance(c.type, JSON)}


def _write_csv(table: Table, chunks: Iterator[list[dict[str, Any]]], path: Path) -> int:
    as_json = _json_columns(table)
    n = 0
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=[c.name for c in table.columns])
        w.writeheader()
        for rows in chunks:
            for r in rows:
                w.writerow({k: json.dumps(v) if k in as_json and v is not None else v
                            for k, v in r.items()})
            n += len(rows)
    return n


def _numbers(v: Any) -> bool:
    return isinstance(v, list) and all(isinstance(x, int | float) and not isinstance(x, bool)
                                       for x in v)


def _arrow_type(column: Any, values: list[Any]) -> Any:
    """The Parquet type of a column, from its SQL type (JSON: a list of numbers when every
    value of the first chunk is one, else JSON text)."""
    import pyarrow as pa
    from sqlalchemy import JSON

    t = column.type.python_type if not isinstance(column.type, JSON) else None
    if t is None:
        return pa.list_(pa.float64()) if values and all(v is None or _numbers(v)
                                                          for v in values) else pa.string()
    return {int: pa.int64(), float: pa.float64(), bool: pa.bool_(), str: pa.string()}.get(
        t, pa.timestamp("us"))


def _write_parquet(table: Table, chunks: Iterator[list[dict[str, Any]]], path: Path) -> int:
    import pyarrow as pa
    import pyarrow.parquet as pq

    writer: pq.ParquetWriter | None = None
    schema: pa.Schema | None = None
    n = 0
    try:
        for rows in chunks:
            if schema is None:  # decided on the first chunk, kept for the others
                schema = pa.schema([(c.name, _arrow_type(c, [r[c.name] for r in rows]))
                                    for c in table.columns])
                writer = pq.ParquetWriter(path, schema)
            data = {}
            for field in schema:
                values = [r[field.name] for r in rows]
                if field.type == pa.string():
                    values = [v if v is None or isinstance(v, str) else json.dumps(v)
                              for v in values]
                data[field.name] = values
            writer.write_table(pa.table(data, schema=schema))
            n += len(rows)
        if writer is None:  # an empty table: its columns, no rows
            empty = pa.schema([(c.name, _arrow_type(c, [])) for c in table.columns])
            pq.write_table(empty.empty_table(), path)
    finally:
        if writer is not None:
            writer.close()
    return n
