"""Writing output files so that a failure never leaves a half-written one behind."""

from __future__ import annotations

import contextlib
import os
import re
from collections.abc import Callable, Iterator
from pathlib import Path


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; move it into place only on success."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")
    try:
        yield tmp
        if not tmp.exists():
            raise RuntimeError(f"nothing was written to {path}")
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)


def writable_output(path: str | Path) -> None:
    """Fail now, not after an hour of work, if ``path`` cannot be written."""
    from tol.errors import InputError

    path = Path(path)
    parent = path.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if path.is_dir() or not parent.is_dir() or not os.access(parent, os.W_OK):
        raise InputError(f"cannot write {path}")


def write_atomic(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


@contextlib.contextmanager
def atomic_folder(path: str | Path) -> Iterator[Path]:
    """Yield a temporary folder beside ``path`` for a set of files; on success it becomes
    ``path`` (or, if ``path`` exists, its entries move into it one by one, each replace
    atomic, a sub-folder replaced whole); on failure it is removed, so the set appears
    whole or not at all."""
    import shutil

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    try:
        yield tmp
        if not path.exists():
            tmp.rename(path)
        else:
            for entry in sorted(tmp.iterdir()):
                target = path / entry.name
                if entry.is_dir() and target.is_dir():  # a folder: the old one aside, whole
                    old = tmp.with_name(f"{tmp.name}.old")
                    target.rename(old)
                    entry.rename(target)
                    shutil.rmtree(old)
                else:
                    entry.replace(target)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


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
    and its folder must be writable, checked before any work is done."""
    import argparse

    def check(value: str) -> Path:
        path = Path(value)
        if path.suffix.lower() not in suffixes:
            raise argparse.ArgumentTypeError(
                f"{value}: the file name must end in {' or '.join(suffixes)}")
        from tol.errors import InputError

        try:
            writable_output(path)
        except InputError as e:
            raise argparse.ArgumentTypeError(str(e)) from None
        return path

    return check
