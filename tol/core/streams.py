"""What tol prints: shown on any terminal, and never a password.

Names come from users and files, so stdout must take any character (written as an
escape where its encoding cannot); what tol prints may be pasted, logged or shared, so
every URL's password is replaced before it reaches a stream.
"""

from __future__ import annotations

import io
import locale
import re
import sys
from typing import TextIO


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
