"""Writing output files so that a failure never leaves a half-written one behind, and
never replaces what is not an output.

Every writer goes through :func:`writable_output`: an output is a new path or a regular
file (a folder output: a new path or a folder), so a device node, a FIFO, a socket or a
symbolic link named as an output is refused before any work starts instead of being
replaced by a file (``-o /dev/null`` as root would replace the system's ``/dev/null``).
"""

from __future__ import annotations

import contextlib
import os
import re
import stat
from collections.abc import Callable, Iterator
from pathlib import Path

from tol.core.errors import InputError

FILE_NAME_MAX = 255  # bytes in a file name, where the file system does not say


def _kind(mode: int) -> str:
    """What a file is, in words."""
    for test, name in ((stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISFIFO, "a FIFO"), (stat.S_ISSOCK, "a socket"),
                       (stat.S_ISLNK, "a symbolic link"), (stat.S_ISDIR, "a folder"),
                       (stat.S_ISREG, "a file")):
        if test(mode):
            return name
    return "not a regular file"


def _existing_folder(path: Path) -> Path:
    """The nearest ancestor of ``path`` that exists (where its missing folders would be
    made)."""
    parent = path.parent
    while not os.path.lexists(parent) and parent != parent.parent:
        parent = parent.parent
    return parent


def name_max(folder: Path) -> int:
    """The longest file name, in bytes, that the file system of ``folder`` takes."""
    try:
        return os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError):
        return FILE_NAME_MAX


def check_file_name(path: str | Path) -> Path:
    """``path`` if its file system can hold its name (no NUL byte, no lone surrogate, no
    part longer than the file system takes), else one line saying why not."""
    path = Path(path)
    try:
        names = [os.fsencode(part) for part in path.parts]
    except UnicodeError:  # a lone surrogate: no file system name can hold it
        raise InputError(f"cannot write {str(path)!r}: not a file name") from None
    if any(b"\0" in name for name in names):
        raise InputError(f"cannot write {str(path)!r}: a NUL byte is not allowed in a file "
                         "name")
    longest = name_max(_existing_folder(path))
    for name in names:
        if len(name) > longest:
            raise InputError(f"cannot write {_shortened(path)}: a name of {len(name)} bytes, "
                             f"more than the {longest} its file system takes")
    return path


def writable_output(path: str | Path, folder: bool = False) -> Path:
    """Refuse now, not after an hour of work, an output that cannot or must not be
    written: anything but a new path or a regular file (with ``folder``: a folder, or a
    link to one), a name its file system cannot hold, a folder that cannot be written.

    The one check of every writer (:func:`atomic_path` and :func:`atomic_folder` make it
    again just before they replace anything); returns ``path`` as a Path."""
    path = check_file_name(path)
    parent = _existing_folder(path)
    try:
        info = os.lstat(path)
    except FileNotFoundError:
        info = None
    except OSError as e:  # a regular file used as a folder
        raise InputError(f"cannot write {path}: {e.strerror}") from None
    if info is not None and folder and stat.S_ISLNK(info.st_mode) and path.is_dir():
        info = os.stat(path)  # a link to a folder is that folder (a dangling one is not)
    if info is not None and not (stat.S_ISDIR if folder else stat.S_ISREG)(info.st_mode):
        raise InputError(f"cannot write {path}: it is {_kind(info.st_mode)}, and tol replaces "
                         f"only {'folders' if folder else 'regular files'}")
    if not parent.is_dir() or not os.access(parent, os.W_OK):
        raise InputError(f"cannot write {path}: {parent} is not a folder this process may "
                         "write")
    return path


def _shortened(path: Path) -> str:
    """A path for a message, its middle left out when it is long."""
    text = str(path)
    return text if len(text) <= 80 else f"{text[:40]}...{text[-30:]}"


def temporary_name(path: Path, tag: str) -> Path:
    """A hidden name beside ``path`` with this process's id and ``tag``: what a writer
    writes before the move into place. It keeps the suffix (writers choose the format
    by it) and shortens the rest to what the file system takes, so that every name
    :func:`writable_output` accepts has one."""
    tail = f".{os.getpid()}{tag}{path.suffix}"
    stem = os.fsencode(path.name[: len(path.name) - len(path.suffix)])
    room = name_max(_existing_folder(path)) - 1 - len(os.fsencode(tail))
    return path.with_name(f".{os.fsdecode(stem[:max(room, 1)])}{tail}")


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; move it into place only on success."""
    path = writable_output(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = temporary_name(path, ".tmp")
    try:
        yield tmp
        if not tmp.exists():
            raise RuntimeError(f"nothing was written to {path}")
        writable_output(path)  # still a regular file or nothing: it may have changed since
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)


def write_atomic(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


MANIFEST = ".tol-made"  # in every folder tol writes whole: the files it wrote there


@contextlib.contextmanager
def atomic_folder(path: str | Path) -> Iterator[Path]:
    """Yield a temporary folder beside ``path`` for a set of files; on success it becomes
    ``path``, replacing a folder tol wrote before as a whole; on failure it is removed, so
    the set appears whole or not at all. A folder holding anything tol did not write
    there as it is (its :data:`MANIFEST` lists each file tol wrote with its SHA-256) is
    refused before any work, so that no file of the user's is ever replaced or deleted; a
    link to a folder is written through."""
    import shutil

    path = writable_output(path, folder=True)
    if path.is_symlink() and path.is_dir():
        path = path.resolve()
    if path.is_dir():
        foreign = not_written_by_tol(path)
        if foreign:
            shown = ", ".join(foreign[:3]) + (f" and {len(foreign) - 3} more"
                                              if len(foreign) > 3 else "")
            raise InputError(f"cannot write {path}: it holds files tol did not write there "
                             f"({shown}); name a new or empty folder")
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = temporary_name(path, ".tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    try:
        yield tmp
        made = sorted(f for f in tmp.rglob("*") if not f.is_dir())
        (tmp / MANIFEST).write_text("".join(f"{_digest(f)}  {f.relative_to(tmp)}\n"
                                            for f in made), encoding="utf-8")
        if not path.exists():
            tmp.rename(path)
            return
        old = temporary_name(path, ".old")  # tol's own earlier folder: aside, then gone
        path.rename(old)
        tmp.rename(path)
        shutil.rmtree(old)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def not_written_by_tol(folder: Path) -> list[str]:
    """The files of ``folder`` (relative, sorted) that tol did not write there as they are:
    not in its manifest, or changed since (by their SHA-256)."""
    listed = {}
    try:
        for line in (folder / MANIFEST).read_text(encoding="utf-8").splitlines():
            digest, _, name = line.partition("  ")
            listed[name] = digest
    except (OSError, UnicodeDecodeError):
        pass
    out = []
    for f in sorted(folder.rglob("*")):
        mode = os.lstat(f).st_mode
        name = str(f.relative_to(folder))
        if stat.S_ISDIR(mode) or f.name == MANIFEST:
            continue
        if not stat.S_ISREG(mode):  # never opened: a FIFO would block, a device answer
            out.append(f"{name}, {_kind(mode)}")
        elif listed.get(name) != _digest(f):
            out.append(name)
    return out


def _digest(path: Path) -> str:
    import hashlib

    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


UNSAFE = re.compile(r"[^A-Za-z0-9 _.+-]")


def file_stem(name: str) -> str:
    """A file name made from data (a genome's name, an individual's key): separators and
    other unsafe characters become '_' and leading dots go, so that a name like
    ``../../x`` can never point outside the folder it is written into."""
    return UNSAFE.sub("_", name).lstrip(".") or "_"


FIGURE_SUFFIXES = (".png", ".pdf", ".svg", ".jpg")  # what matplotlib writes here


PICTURE_SUFFIXES = (".png", ".jpg", ".jpeg")  # what OpenCV writes


# OpenCV's codec per video suffix: VP9 WebM plays in every browser; MPEG-4 Part 2 (mp4v)
# in players such as VLC but not in Chrome or Firefox (OpenCV here has no H.264).
VIDEO_CODECS = {".webm": "VP90", ".mp4": "mp4v"}


VIDEO_SUFFIXES = tuple(VIDEO_CODECS)


def output_file(*suffixes: str) -> Callable[[str], Path]:
    """An argparse ``type`` for an output file: the name must end in one of ``suffixes``
    (any name without them) and pass :func:`writable_output`, before any work is done."""
    import argparse

    def check(value: str) -> Path:
        path = Path(value)
        if suffixes and path.suffix.lower() not in suffixes:
            raise argparse.ArgumentTypeError(
                f"{value}: the file name must end in {' or '.join(suffixes)}")
        try:
            return writable_output(path)
        except InputError as e:
            raise argparse.ArgumentTypeError(str(e)) from None

    return check
