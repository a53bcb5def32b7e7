"""Text that enters from files and the command line, checked where it enters.

A name or an id travels far: into MuJoCo (C strings, where a NUL byte ends the name),
into SQLite and PostgreSQL (UTF-8 text; PostgreSQL refuses NUL), into file names and
into one-line messages. So text that any of them cannot hold is refused when it is
read, not when the stage that cannot hold it is reached, after work has been done.
"""

from __future__ import annotations

import io
import locale
import re
import sys
from typing import TextIO

from tol.errors import InputError


def check_text(value: object, what: str, empty: bool = False) -> str:
    """``value`` if it is a string that every stage can hold (UTF-8, no control
    characters such as NUL or a line break, a tab aside; not empty unless ``empty``), else raise
    :class:`InputError` naming ``what``."""
    if not isinstance(value, str):
        raise InputError(f"{what} must be a string, got {value!r}")
    if not value and not empty:
        raise InputError(f"{what} must not be empty")
    try:
        value.encode("utf-8")
    except UnicodeEncodeError:  # a lone surrogate, as JSON's \ud800 gives
        raise InputError(f"{what} {value!r} is not valid Unicode (a lone surrogate)") from None
    bad = next((c for c in value if (ord(c) < 0x20 and c != "\t") or ord(c) == 0x7F), None)
    if bad is not None:
        raise InputError(f"{what} {value!r} holds the control character {bad!r}")
    return value


def can_show(text: str, stream: TextIO | None = None) -> bool:
    """Whether ``text`` can be shown on ``stream`` (default: stdout) as it is. Both the
    stream's encoding and the locale's must hold it: under ``LC_ALL=C`` Python writes
    UTF-8 (its UTF-8 mode), but the terminal shows ASCII."""
    stream = stream or sys.stdout
    for encoding in (getattr(stream, "encoding", None) or "utf-8", locale.getencoding()):
        try:
            text.encode(encoding)
        except (UnicodeEncodeError, LookupError):
            return False
    return True


def printable_output() -> None:
    """Let stdout show any text: where its encoding is not UTF-8 (a C locale without
    Python's UTF-8 mode, PYTHONIOENCODING=ascii), characters it cannot hold are written
    as escapes (a name's ``\\xfc``) instead of stopping the command. stderr does so
    already."""
    stream = sys.stdout
    if isinstance(stream, io.TextIOWrapper) and \
            stream.encoding.lower().replace("-", "") != "utf8":
        stream.reconfigure(errors="backslashreplace")


def parse_problem(e: ValueError) -> str:
    """What a parser's ValueError says, for one line: Python's refusal of integers with
    more digits than :func:`sys.get_int_max_str_digits` ends by telling how to lift the
    limit, which is not the user's to do."""
    text = str(e)
    if "integer string conversion" in text:
        return f"an integer of more than {sys.get_int_max_str_digits()} digits"
    return text.splitlines()[0] if text else type(e).__name__


CREDENTIALS = re.compile(r"(\b[A-Za-z][\w+.-]*://[^:/@\s]*):[^@\s]*@")  # scheme://user:password@


def redacted(text: str) -> str:
    """``text`` with the password of every URL in it replaced by ``***``: what tol prints
    may be pasted, logged or shared, a database password never."""
    return CREDENTIALS.sub(r"\1:***@", text)


class Redacting(io.TextIOBase):
    """A text stream that writes through to ``inner`` with :func:`redacted` applied."""

    def __init__(self, inner: TextIO) -> None:
        self.inner = inner

    def write(self, text: str) -> int:
        self.inner.write(redacted(text))
        return len(text)

    def flush(self) -> None:
        self.inner.flush()

    def isatty(self) -> bool:
        return self.inner.isatty()

    def fileno(self) -> int:
        return self.inner.fileno()

    @property
    def encoding(self) -> str:  # type: ignore[override]
        return getattr(self.inner, "encoding", "utf-8")

    def __getattr__(self, name: str) -> object:  # the rest of the stream, as it is
        return getattr(self.inner, name)
