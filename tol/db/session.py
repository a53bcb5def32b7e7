"""Opening a database: a URL (SQLite by default), WAL mode and a busy timeout.

A notebook can read a running experiment: SQLite runs in WAL mode, so readers never
block the writer, and every connection waits up to 30 s for a lock instead of failing.
A plain path is taken as an SQLite file; ``postgresql://...`` works through the same
models.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import json
import os
import shlex
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import networkx as nx
from sqlalchemy import Engine, create_engine, event, inspect, make_url, select
from sqlalchemy.exc import SQLAlchemyError
from sqlalchemy.orm import Session, sessionmaker

from tol.db.migrations import SCHEMA_VERSION, migrate
from tol.db.models import Base, GenomeRecord, Meta
from tol.errors import InputError
from tol.genome.graph import module_stats
from tol.genome.io import genome_to_dict
from tol.places import database_of

DEFAULT_FILE = database_of("tol")  # relative to the working directory
DEFAULT_URL = f"sqlite:///{DEFAULT_FILE}"
BUSY_SECONDS = 30.0  # how long SQLite waits for another writer; URL: ?timeout=SECONDS


def genome_hash(g: nx.DiGraph) -> str:
    """Identity of a body plan: its modules and connections, whatever its name."""
    graph = genome_to_dict(g)
    graph.pop("name", None)
    return hashlib.sha256(json.dumps(graph, sort_keys=True).encode()).hexdigest()


def normalise_url(url: str | None) -> str:
    """A SQLAlchemy URL from a URL or a file path."""
    if not url:
        return DEFAULT_URL
    return url if "://" in url else f"sqlite:///{url}"


def absolute_url(url: str) -> str:
    """The URL as a process with another working directory (a worker) must be given it."""
    path = sqlite_path(url)
    query = url.partition("?")[2]
    return url if path is None else f"sqlite:///{path.resolve()}" + (f"?{query}" if query else "")


def sqlite_path(url: str) -> Path | None:
    if not url.startswith("sqlite:///"):
        return None
    rest = url[len("sqlite:///"):].partition("?")[0]
    return None if rest in ("", ":memory:") else Path(rest)


def busy_seconds(url: str) -> float:
    """How long to wait for a lock another process holds: the URL's ``timeout``."""
    try:
        return float(make_url(url).query.get("timeout", BUSY_SECONDS))
    except (ValueError, TypeError):
        raise InputError(f"{url}: timeout must be a number of seconds") from None


@dataclass
class Database:
    """An engine and a session factory over the tol schema."""

    url: str
    engine: Engine
    sessions: sessionmaker[Session]

    def session(self) -> Session:
        return self.sessions()

    def genome_id(self, session: Session, g: nx.DiGraph) -> int:
        """The id of a genome's row, adding it on first sight (the first name is kept)."""
        digest = genome_hash(g)
        found = session.scalar(select(GenomeRecord.id).where(GenomeRecord.hash == digest))
        if found is not None:
            return found
        stats = module_stats(g)
        rec = GenomeRecord(hash=digest, name=str(g.graph.get("name", "robot")),
                           graph=genome_to_dict(g), modules=stats["modules"],
                           hinges=stats["hinges"], bricks=stats["bricks"],
                           counts=stats["counts"])
        session.add(rec)
        session.flush()
        return rec.id

    def close(self) -> None:
        self.engine.dispose()


def open_database(url: str | None = None, create: bool = True,
                  upgrade: bool = False) -> Database:
    """Connect (creating the schema when ``create``); bad URLs raise InputError.

    With ``create=False`` a missing SQLite file is an error and nothing is written. A file
    that holds another program's tables, or tol's of a newer schema, is refused untouched;
    one of an older schema is migrated with ``upgrade``, else refused naming the command
    that upgrades it.
    """
    url = normalise_url(url)
    path = sqlite_path(url)
    if path is not None:
        if not create and not path.is_file():
            raise InputError(f"database {path} does not exist")
        if create:
            try:
                path.parent.mkdir(parents=True, exist_ok=True)
            except OSError as e:
                raise InputError(f"cannot create the database folder {path.parent}: "
                                 f"{e.strerror}") from None
    read_only = path is not None and not (create or upgrade) and not _writable(path)
    with _file_lock(path, create or upgrade):
        if path is not None and path.is_file():
            _check_foreign(str(path), _sqlite_tables(path))
        try:
            busy = busy_seconds(url)
            engine = create_engine(_read_only_url(path) if read_only else url,
                                   connect_args={"timeout": busy} if path is not None else {})
        except (SQLAlchemyError, ImportError, ValueError) as e:
            raise InputError(f"cannot open database {url}: {e}") from None
        if engine.dialect.name == "sqlite":
            event.listen(engine, "connect", functools.partial(
                _sqlite_read_pragmas if read_only else _sqlite_pragmas, busy_ms=int(busy * 1000)))
        try:
            tables = set(inspect(engine).get_table_names())  # (SQLite: the switch to WAL)
            if path is None:
                _check_foreign(url, tables)
            if Meta.__tablename__ in tables:
                _check_version(engine, url, upgrade)
            if create:
                Base.metadata.create_all(engine)
                with Session(engine) as s:
                    if s.get(Meta, "schema_version") is None:
                        s.add(Meta(key="schema_version", value=str(SCHEMA_VERSION)))
                        s.commit()
            elif "learning_runs" not in tables:
                raise InputError(f"{url} is not a tol database")
        except InputError:
            engine.dispose()
            raise
        except SQLAlchemyError as e:
            engine.dispose()
            reason = str(getattr(e, "orig", None) or e).strip().splitlines()[0]
            raise InputError(f"cannot use database {url}: {reason}") from None
    return Database(url, engine, sessionmaker(engine, expire_on_commit=False))


@contextlib.contextmanager
def _file_lock(path: Path | None, create: bool) -> Iterator[None]:
    """Processes opening one SQLite file at once take turns while it is checked, its schema
    made and WAL switched on: an exclusive lock to create, a shared one to read. The lock
    is a flock on the file's folder, never on the file: closing any descriptor of the
    database file would drop every fcntl lock SQLite holds on it in this process, and a
    connection that then believes itself alone deletes the WAL index under the others.
    Server databases serialise their own DDL."""
    if path is None:
        yield
        return
    import fcntl

    folder = path.parent
    target = path if path.exists() else folder
    if not os.access(target, os.W_OK if create else os.R_OK):
        raise InputError(f"cannot {'write' if create else 'read'} the database {path}: "
                         f"{'read-only' if create else 'unreadable'} "
                         f"{'file' if target == path else 'folder'}")
    try:
        fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    except OSError as e:
        raise InputError(f"cannot open the database folder {folder}: {e.strerror}") from None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX if create else fcntl.LOCK_SH)
        yield
    finally:
        os.close(fd)  # releases the lock


def _sqlite_tables(path: Path) -> set[str]:
    """The tables of an SQLite file, read without changing a byte of it (read-only, and
    before the switch to WAL, which rewrites the header)."""
    import sqlite3

    if path.stat().st_size == 0:
        return set()
    try:
        con = sqlite3.connect(_read_only_uri(path), uri=True)
        try:
            rows = con.execute("SELECT name FROM sqlite_master WHERE type = 'table'").fetchall()
        finally:
            con.close()
    except sqlite3.DatabaseError as e:
        raise InputError(f"{path} is not an SQLite database ({e})") from None
    return {name for (name,) in rows}


def _check_foreign(where: str, tables: set[str]) -> None:
    """Never add tol's tables to another program's database."""
    if tables and Meta.__tablename__ not in tables:
        shown = ", ".join(sorted(tables)[:5]) + (", ..." if len(tables) > 5 else "")
        raise InputError(f"{where} holds another program's tables ({shown}), not tol's: "
                         "left untouched; give tol a database of its own")


class OlderSchema(InputError):
    """A tol database of an older schema version, not yet upgraded."""

    def __init__(self, message: str, version: int) -> None:
        super().__init__(message)
        self.version = version


def upgrade_database(url: str) -> tuple[int, int]:
    """Migrate a database to this tol's schema: (version before, version after)."""
    try:
        open_database(url, create=False).engine.dispose()
        return SCHEMA_VERSION, SCHEMA_VERSION
    except OlderSchema as e:
        before = e.version
    open_database(url, create=False, upgrade=True).engine.dispose()
    return before, SCHEMA_VERSION


def schema_version(engine: Engine) -> int:
    with Session(engine) as s:
        row = s.get(Meta, "schema_version")
    return int(row.value) if row is not None else SCHEMA_VERSION


def _check_version(engine: Engine, url: str, upgrade: bool) -> None:
    """A database written by a newer tol is refused: this one would misread it. An older
    one is migrated when asked to, else refused with the command that does it."""
    version = schema_version(engine)
    if version > SCHEMA_VERSION:
        raise InputError(f"{url} has schema version {version}, newer than this tol's "
                         f"{SCHEMA_VERSION}: upgrade tol to read it")
    if version < SCHEMA_VERSION:
        if not upgrade:
            path = sqlite_path(url)
            raise OlderSchema(f"{url} has schema version {version}, older than this tol's "
                              f"{SCHEMA_VERSION}: upgrade it with: tol db upgrade "
                              f"{shlex.quote(str(path) if path else url)}", version)
        with engine.begin() as con:
            migrate(con, version)


def _writable(path: Path) -> bool:
    """Whether this process may change the file and make its WAL files beside it (False
    on a read-only file, folder or medium)."""
    return os.access(path, os.W_OK) and os.access(path.parent, os.W_OK)


def _read_only(path: Path) -> str:
    """Read without writing a byte: SQLite's read-only mode, and on a folder where not
    even its shared-memory file can be made (a read-only medium), as an immutable file,
    which is only right when no write-ahead log is left beside it."""
    if os.access(path.parent, os.W_OK):
        return "mode=ro"
    if Path(f"{path}-wal").exists():
        raise InputError(f"{path} has an unfinished write-ahead log beside it on a read-only "
                         f"folder ({path.name}-wal): copy both files somewhere writable")
    return "mode=ro&immutable=1"


def _read_only_uri(path: Path) -> str:
    return f"{path.resolve().as_uri()}?{_read_only(path)}"


def _read_only_url(path: Path) -> str:
    return f"sqlite:///file:{path.resolve()}?{_read_only(path)}&uri=true"


def database_fault(e: BaseException) -> str | None:
    """One line for a database that failed under a command (a full disk, a lock held too
    long, a read-only file), or None for any other error."""
    from sqlalchemy.exc import IntegrityError, OperationalError

    if not isinstance(e, OperationalError | IntegrityError):
        return None
    reason = str(getattr(e, "orig", None) or e).splitlines()[0]
    if isinstance(e, IntegrityError):  # e.g. a run taken over while this process slept
        return (f"the database refused a write that would duplicate a row ({reason}): is "
                "another process running the same experiment?")
    if "full" in reason:
        return f"the disk is full ({reason}): free some space, then resume"
    if "locked" in reason or "busy" in reason:
        return (f"the database stayed locked by another process past the busy timeout "
                f"({reason}); wait longer with ?timeout=SECONDS in its URL (default "
                f"{BUSY_SECONDS:.0f})")
    if "readonly" in reason or "read-only" in reason:
        return f"the database is read-only ({reason})"
    return f"the database failed: {reason}"


def _sqlite_read_pragmas(dbapi_connection, _record, busy_ms: int) -> None:
    cur = dbapi_connection.cursor()
    cur.execute(f"PRAGMA busy_timeout={busy_ms}")
    cur.execute("PRAGMA foreign_keys=ON")
    cur.close()


def _sqlite_pragmas(dbapi_connection, _record, busy_ms: int) -> None:
    cur = dbapi_connection.cursor()
    cur.execute(f"PRAGMA busy_timeout={busy_ms}")
    cur.execute("PRAGMA journal_mode=WAL")
    cur.execute("PRAGMA synchronous=NORMAL")
    cur.execute("PRAGMA foreign_keys=ON")
    cur.close()
