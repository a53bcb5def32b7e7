"""Opening a database: a URL (SQLite by default), WAL mode and a busy timeout.

A notebook can read a running experiment: SQLite runs in WAL mode, so readers never
block the writer, and every connection waits up to 30 s for a lock instead of failing.
A plain path is taken as an SQLite file; ``postgresql://...`` works through the same
models.
"""

from __future__ import annotations

import contextlib
import errno
import functools
import math
import os
import re
import shlex
import stat
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sqlalchemy import Engine, create_engine, event, insert, inspect, make_url, select
from sqlalchemy.dialects.postgresql import insert as postgresql_insert
from sqlalchemy.dialects.sqlite import insert as sqlite_insert
from sqlalchemy.exc import ArgumentError, OperationalError, SQLAlchemyError
from sqlalchemy.orm import Session, sessionmaker

from tol.core.errors import InputError
from tol.core.places import DEFAULT_DATABASE
from tol.core.writing import check_file_name, writable_output
from tol.db.limits import check_values, checked_sessions
from tol.db.migrations import SCHEMA_VERSION, migrate
from tol.db.models import (
    Base,
    Experiment,
    GenomeRecord,
    Individual,
    LearningRun,
    Meta,
    PopulationMember,
    ScenarioRun,
    TrialRecord,
)

DEFAULT_URL = f"sqlite:///{DEFAULT_DATABASE}"
BUSY_SECONDS = 30.0  # how long SQLite waits for another writer; URL: ?timeout=SECONDS
MAX_BUSY_SECONDS = 86_400.0  # a day: the longest wait a URL may ask for


def normalise_url(url: str | Path | None) -> str:
    """A SQLAlchemy URL from a URL or a file path."""
    if not url:
        return DEFAULT_URL
    url = str(url)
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
        seconds = float(make_url(url).query.get("timeout", BUSY_SECONDS))
    except (ValueError, TypeError, ArgumentError):
        seconds = math.nan
    if not 0.0 <= seconds <= MAX_BUSY_SECONDS:  # NaN too
        raise InputError(f"{url}: timeout must be a number of seconds from 0 to "
                         f"{MAX_BUSY_SECONDS:.0f}")
    return seconds


def _check_url(url: str) -> None:
    """Refuse a URL that cannot hold a tol database: not a URL, or SQLite in memory (it
    would end with the command and keep nothing)."""
    try:
        parsed = make_url(url)
    except (ArgumentError, ValueError) as e:
        raise InputError(f"{url} is not a database URL ({e})") from None
    if parsed.get_backend_name() == "sqlite" and (
            parsed.database in (None, "", ":memory:") or parsed.query.get("mode") == "memory"):
        raise InputError(f"{url} is a database in memory, which keeps nothing after the "
                         "command: give a file (sqlite:///FILE.db or FILE.db)")


@dataclass
class Database:
    """An engine and a session factory over the tol schema."""

    url: str
    engine: Engine
    sessions: sessionmaker[Session]

    def session(self) -> Session:
        return self.sessions()

    def genome_id(self, session: Session, facts: dict[str, Any]) -> int:
        """The id of a genome's row, adding it on first sight (the first name is kept).
        ``facts`` are the row's values as the genome package computes them
        (:func:`tol.genome.io.genome_facts`): the records know no genome."""
        found = session.scalar(select(GenomeRecord.id).where(
            GenomeRecord.hash == facts["hash"]))
        return found if found is not None else self.add_genome(session, facts)

    def add_genome(self, session: Session, facts: dict[str, Any]) -> int:
        """Insert a genome's row unless it is there; its id either way.

        Processes that meet a new genome at once (several runs starting on one new
        database) both find no row; the insert does nothing where another one came
        first (``ON CONFLICT DO NOTHING`` on SQLite and PostgreSQL), so neither fails,
        and both read the one row.
        """
        values = dict(facts)
        check_values(GenomeRecord.__table__, values)
        upsert = {"sqlite": sqlite_insert, "postgresql": postgresql_insert}.get(
            session.get_bind().dialect.name)
        if upsert is None:  # another server: a plain insert (its race stays)
            session.execute(insert(GenomeRecord).values(**values))
        else:
            session.execute(upsert(GenomeRecord).values(**values)
                            .on_conflict_do_nothing(index_elements=["hash"]))
        return session.scalar(select(GenomeRecord.id).where(GenomeRecord.hash == values["hash"]))

    def close(self) -> None:
        self.engine.dispose()


def open_database(url: str | Path | None = None, create: bool = True,
                  upgrade: bool = False, writes: bool = False) -> Database:
    """Connect (creating the schema when ``create``); bad URLs raise InputError.

    A database is tol's only if its ``meta`` table says so (a numeric ``schema_version``)
    and it holds tol's tables; anything else (another program's file, one with only a
    ``meta`` table or only views, a damaged file, one of a newer tol) is refused left
    byte for byte as it was: an SQLite file is read for that without writing or making
    a byte, before the switch to WAL. Only an empty file or none is made a tol database
    (with ``create``; otherwise a missing one is an error and nothing is written). One of
    an older schema is migrated with ``upgrade``, else refused naming the command that
    upgrades it. ``writes``: the caller will store into an existing database, so one this
    process may not change is refused now, before any work, not at the first commit.
    """
    url = normalise_url(url)
    _check_url(url)
    busy = busy_seconds(url)
    path = sqlite_path(url)
    if path is not None:
        _check_file(path, create)
        if create:
            try:
                path.parent.mkdir(parents=True, exist_ok=True)
            except OSError as e:
                if e.errno == errno.ENOSPC:
                    raise
                raise InputError(f"cannot create the database folder {path.parent}: "
                                 f"{e.strerror}") from None
    read_only = path is not None and not (create or upgrade) and not _writable(path)
    if read_only and writes:
        raise InputError(f"database {url} is read-only here (the file or its folder): this "
                         "command stores into it")
    with _file_lock(path, create or upgrade):
        existed = path is not None and path.exists()
        version = _file_version(path) if existed else None
        if path is not None:
            _check_version(version, url, create, upgrade)
        try:
            engine = create_engine(_read_only_url(path) if read_only else url,
                                   connect_args={"timeout": busy} if path is not None else {})
        except (SQLAlchemyError, ImportError, ValueError) as e:
            raise InputError(f"cannot open database {url}: {e}") from None
        if engine.dialect.name == "sqlite":
            event.listen(engine, "connect", functools.partial(
                _sqlite_read_pragmas if read_only else _sqlite_pragmas, busy_ms=int(busy * 1000)))
        try:
            if path is None:  # a server's database: the same rule, read through the engine
                version = _server_version(engine, url)
                _check_version(version, url, create, upgrade)
            if version is None:
                _create_schema(engine)
            elif version < SCHEMA_VERSION:
                with engine.begin() as con:
                    migrate(con, version)
            else:
                with engine.connect():  # SQLite: the switch to WAL, now that it is tol's
                    pass
        except InputError:
            engine.dispose()
            raise
        except SQLAlchemyError as e:
            engine.dispose()
            if path is not None and not existed:  # what this call made, not a 0-byte file
                for made in (path, *(Path(f"{path}{end}") for end in SIDE_FILES)):
                    made.unlink(missing_ok=True)
            reason = str(getattr(e, "orig", None) or e).strip().splitlines()[0]
            if isinstance(e, OperationalError) and _machine_fault(reason):
                raise  # the machine's fault (a full disk, a lock held too long): exit 1
            raise InputError(f"cannot use database {url}: {reason}") from None
    return Database(url, engine, checked_sessions(sessionmaker(engine,
                                                               expire_on_commit=False)))


SIDE_FILES = ("-wal", "-shm", "-journal")  # what SQLite makes beside a database file


def _check_file(path: Path, create: bool) -> None:
    """A database file is written in place: it must be a regular file (or, to create one,
    nothing yet), never a device, a FIFO or a folder."""
    check_file_name(path)
    try:
        info = path.stat()
    except FileNotFoundError:
        if not create:
            raise InputError(f"database {path} does not exist") from None
        writable_output(path)  # a name the file system can hold, in a writable folder
        return
    except (OSError, ValueError) as e:
        reason = e.strerror if isinstance(e, OSError) and e.strerror else str(e)
        raise InputError(f"cannot open the database {path}: {reason}") from None
    if not stat.S_ISREG(info.st_mode):
        raise InputError(f"{path} is not a database file: it is "
                         f"{'a folder' if stat.S_ISDIR(info.st_mode) else 'a special file'}")


def _create_schema(engine: Engine) -> None:
    """tol's tables and its ``meta`` row in one transaction, so that no process that
    stops half-way leaves a file with tables that are not yet tol's."""
    with engine.connect() as con:
        if engine.dialect.name == "sqlite":  # pysqlite would commit each CREATE by itself
            con.exec_driver_sql("BEGIN IMMEDIATE")
        Base.metadata.create_all(con)
        con.execute(insert(Meta).values(key="schema_version", value=str(SCHEMA_VERSION)))
        con.commit()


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


def _file_version(path: Path) -> int | None:
    """The schema version of the tol database in an SQLite file, or None if the file is
    empty; read without changing a byte of it or making one beside it (read-only, before
    the switch to WAL, which rewrites the header), after SQLite's own check that the file
    is whole. A file that is damaged, not SQLite or not tol's is refused."""
    import sqlite3

    if path.stat().st_size == 0:
        return None
    try:
        con = sqlite3.connect(_inspection_uri(path), uri=True)
        try:
            schema = con.execute("SELECT type, name FROM sqlite_master").fetchall()
            problem = con.execute("PRAGMA quick_check(1)").fetchone()[0]
            rows = (con.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchall()
                    if ("table", Meta.__tablename__) in schema else None)
        finally:
            con.close()
    except sqlite3.DatabaseError as e:
        if getattr(e, "sqlite_errorname", "") == "SQLITE_NOTADB":
            raise InputError(f"{path} is not an SQLite database ({e})") from None
        if getattr(e, "sqlite_errorname", "") == "SQLITE_CORRUPT":
            raise InputError(f"{path} is damaged ({e}): restore it from a copy") from None
        if "no such column" in str(e):  # a meta table of another shape
            rows = []
        else:
            raise InputError(f"cannot read the database {path} ({e})") from None
    if problem != "ok":  # "*** in database main ***", then what is wrong
        raise InputError(f"{path} is damaged (SQLite's check: {problem.splitlines()[-1]}): "
                         "restore it from a copy")
    return _owned(str(path), {name for kind, name in schema if kind == "table"},
                  {name for _, name in schema}, rows)


def _server_version(engine: Engine, url: str) -> int | None:
    """:func:`_file_version` for a server's database, read through its engine."""
    found = inspect(engine)
    tables = set(found.get_table_names())
    rows = None
    if Meta.__tablename__ in tables:
        with engine.connect() as con:
            try:
                rows = con.execute(select(Meta.value).where(Meta.key == "schema_version")).all()
            except SQLAlchemyError:  # a meta table of another shape
                rows = []
    return _owned(url, tables, tables | set(found.get_view_names()), rows)


# The tables every tol database has had, since schema version 1 (later ones come with
# their migrations): what an older database must hold to be tol's.
FIRST_TABLES = frozenset(m.__tablename__ for m in (
    Meta, GenomeRecord, Experiment, Individual, PopulationMember, LearningRun, TrialRecord,
    ScenarioRun))


def _owned(where: str, tables: set[str], names: set[str], rows: list | None) -> int | None:
    """The rule of ownership: a database is tol's if its ``meta`` table holds a numeric
    ``schema_version`` and it has tol's tables (all of this version's, or for an older
    version those every version had); None for one that holds nothing at all. Everything
    else belongs to another program (or is damaged), and tol neither reads nor changes
    it."""
    if not names:
        return None
    if rows is None or len(rows) != 1:
        shown = ", ".join(sorted(names)[:5]) + (", ..." if len(names) > 5 else "")
        raise InputError(f"{where} holds another program's tables ({shown}), not tol's: "
                         "left untouched; give tol a database of its own")
    value = str(rows[0][0])
    if not re.fullmatch(r"[0-9]{1,9}", value):
        raise InputError(f"{where} has the schema_version {value[:20]!r} in its meta table, "
                         "not a number: not a tol database, or a damaged one; left untouched")
    version = int(value)
    expected = set(Base.metadata.tables) if version == SCHEMA_VERSION else \
        FIRST_TABLES if version < SCHEMA_VERSION else set()  # a newer tol's: its own
    missing = expected - tables
    if missing:
        raise InputError(f"{where} has a meta table but not tol's tables (no "
                         f"{', '.join(sorted(missing))}): another program's database, left "
                         "untouched")
    return version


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


def _check_version(version: int | None, url: str, create: bool, upgrade: bool) -> None:
    """Refuse what this call may not use: an empty database unless it creates one; one
    written by a newer tol (this one would misread it); an older one unless it
    upgrades, naming the command that does."""
    if version is None:
        if not create:
            path = sqlite_path(url)
            raise InputError(f"{path or url} is empty, not a tol database" if path
                             else f"{url} holds no tol database")
        return
    if version > SCHEMA_VERSION:
        raise InputError(f"{url} has schema version {version}, newer than this tol's "
                         f"{SCHEMA_VERSION}: upgrade tol to read it")
    if version < SCHEMA_VERSION and not upgrade:
        path = sqlite_path(url)
        raise OlderSchema(f"{url} has schema version {version}, older than this tol's "
                          f"{SCHEMA_VERSION}: upgrade it with: tol db upgrade "
                          f"{shlex.quote(str(path) if path else url)}", version)


def _writable(path: Path) -> bool:
    """Whether this process may change the file and make its WAL files beside it (False
    on a read-only file, folder or medium)."""
    return os.access(path, os.W_OK) and os.access(path.parent, os.W_OK)


def _read_only(path: Path) -> str:
    """Read without writing or making a byte: as an immutable file where no write-ahead
    log is beside it (in plain read-only mode SQLite would make a shared-memory file to
    read a database in WAL mode); through a live writer's log and its index where both
    are there. A log without its index cannot be read without making one, so that is
    refused."""
    if not Path(f"{path}-wal").exists():
        return "mode=ro&immutable=1"
    if Path(f"{path}-shm").exists() and os.access(path.parent, os.W_OK):
        return "mode=ro"
    raise InputError(f"{path} has an unfinished write-ahead log beside it ({path.name}-wal), "
                     "which this process cannot read without writing: copy the files "
                     "somewhere writable")


def _inspection_uri(path: Path) -> str:
    """How :func:`_file_version` reads a file: as a read-only one is read (nothing made),
    except that a write-ahead log left without its index by an unclean end (a killed
    process) gets its index back where the file may be written, as any SQLite
    connection would make it: a log must be read through its index."""
    if _writable(path) and Path(f"{path}-wal").exists():
        return f"{path.resolve().as_uri()}?mode=ro"
    return _read_only_uri(path)


def _read_only_uri(path: Path) -> str:
    return f"{path.resolve().as_uri()}?{_read_only(path)}"


def _read_only_url(path: Path) -> str:
    return f"sqlite:///file:{path.resolve()}?{_read_only(path)}&uri=true"


def database_fault(e: BaseException) -> tuple[str, int] | None:
    """One line and an exit status for a database that failed under a command, or None
    for any other error: status 1 for the machine's faults (a full disk, a lock held too
    long, a read-only file), 2 for a database found damaged only now (damaged while the
    command ran, or a server's)."""
    from sqlalchemy.exc import DatabaseError, IntegrityError

    if not isinstance(e, DatabaseError):
        return None
    reason = str(getattr(e, "orig", None) or e).splitlines()[0]
    if getattr(e.orig, "sqlite_errorname", "") in ("SQLITE_CORRUPT", "SQLITE_NOTADB"):
        return f"the database is damaged ({reason}): restore it from a copy", 2
    if isinstance(e, IntegrityError):  # e.g. a run taken over while this process slept
        return (f"the database refused a write that would duplicate a row ({reason}): is "
                "another process running the same experiment?", 1)
    if not isinstance(e, OperationalError):
        return None
    return _machine_fault(reason) or f"the database failed: {reason}", 1


def _machine_fault(reason: str) -> str | None:
    """The line for a fault of the machine, not of the input, in SQLite's or a server's
    words: a full disk, a lock held too long, a read-only file."""
    if "full" in reason:
        return f"the disk is full ({reason}): free some space, then resume"
    if "locked" in reason or "busy" in reason:
        return (f"the database stayed locked by another process past the busy timeout "
                f"({reason}); wait longer with ?timeout=SECONDS in its URL (default "
                f"{BUSY_SECONDS:.0f})")
    if "readonly" in reason or "read-only" in reason:
        return f"the database is read-only ({reason})"
    return None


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
