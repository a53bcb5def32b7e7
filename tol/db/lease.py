"""Leases: one live process at a time runs an experiment or a learning run.

A process that runs (or resumes) a row writes its holder (``host:pid``) and a heartbeat
time into it, and a thread renews the heartbeat every ``HEARTBEAT_SECONDS``. Another
process that wants the same row is refused while the lease is live; a lease is free
when it was released, when its heartbeat is older than ``LEASE_SECONDS`` (its holder
died on another machine or lost the database), or at once when its holder was a
process of this machine that no longer exists (kill -9). The claim is a compare-and-set
update, so two processes that try at the same moment cannot both win.
"""

from __future__ import annotations

import contextlib
import os
import socket
import threading
from collections.abc import Iterator

from sqlalchemy import update

from tol.core.errors import InputError
from tol.db.models import Experiment, LearningRun, now
from tol.db.session import Database

HEARTBEAT_SECONDS = 10.0
LEASE_SECONDS = 60.0  # a heartbeat older than this is a dead holder's


def holder() -> str:
    return f"{socket.gethostname()}:{os.getpid()}"


def _alive(held_by: str) -> bool:
    """Whether the holder may still be running (unknowable for another machine's)."""
    host, _, pid = held_by.rpartition(":")
    if host != socket.gethostname() or not pid.isdigit():
        return True
    try:
        os.kill(int(pid), 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process
        return True
    return True


def claim(db: Database, model: type[Experiment] | type[LearningRun], row_id: int,
          what: str) -> None:
    """Take the row's lease, or raise InputError naming who holds it."""
    me = holder()
    with db.session() as s:
        row = s.get(model, row_id)
        held_by, beat = row.lease, row.heartbeat
        if held_by and held_by != me and beat is not None:
            age = (now() - beat).total_seconds()
            if age < LEASE_SECONDS and _alive(held_by):
                host, _, pid = held_by.rpartition(":")
                raise InputError(f"{what} is being run by process {pid} on {host} (its "
                                 f"heartbeat {age:.0f} s ago): wait for it to end or stop "
                                 "it first")
        taken = s.execute(update(model).where(
            model.id == row_id, model.lease.is_(None) if held_by is None
            else model.lease == held_by,
            model.heartbeat.is_(None) if beat is None else model.heartbeat == beat)
            .values(lease=me, heartbeat=now())).rowcount
        s.commit()
    if taken != 1:
        raise InputError(f"{what} was just taken by another process")


def _beat(db: Database, model, row_id: int, stop: threading.Event) -> None:
    me = holder()
    while not stop.wait(HEARTBEAT_SECONDS):
        with contextlib.suppress(Exception), db.session() as s:  # a missed beat is retried
            s.execute(update(model).where(model.id == row_id, model.lease == me)
                      .values(heartbeat=now()))
            s.commit()


def release(db: Database, model, row_id: int) -> None:
    with db.session() as s:
        s.execute(update(model).where(model.id == row_id, model.lease == holder())
                  .values(lease=None, heartbeat=None))
        s.commit()


@contextlib.contextmanager
def leased(db: Database, model: type[Experiment] | type[LearningRun], row_id: int,
           what: str) -> Iterator[None]:
    """Take the row's lease and hold it while the block runs."""
    claim(db, model, row_id, what)
    with kept(db, model, row_id):
        yield


@contextlib.contextmanager
def kept(db: Database, model: type[Experiment] | type[LearningRun], row_id: int
         ) -> Iterator[None]:
    """Renew a lease this process holds while the block runs; release it after."""
    stop = threading.Event()
    beat = threading.Thread(target=_beat, args=(db, model, row_id, stop),
                            name="tol-heartbeat", daemon=True)
    beat.start()
    try:
        yield
    finally:
        stop.set()
        beat.join()
        with contextlib.suppress(Exception):  # the database may be what failed
            release(db, model, row_id)

