"""Text that enters from files and the command line, checked where it enters.

A name or an id travels far: into MuJoCo (C strings, where a NUL byte ends the name),
into SQLite and PostgreSQL (UTF-8 text; PostgreSQL refuses NUL), into file names and
into one-line messages. So text that any of them cannot hold is refused when it is
read, not when the stage that cannot hold it is reached, after work has been done.
"""

from __future__ import annotations

import sys

from tol.core.errors import InputError

MAX_NAME = 255  # characters of a stored name (a genome's, an experiment's): the records' width


def check_text(value: object, what: str, empty: bool = False,
               longest: int | None = None) -> str:
    """``value`` if it is a string that every stage can hold (UTF-8, no control
    characters such as NUL or a line break, a tab aside; not empty unless ``empty``; at
    most ``longest`` characters), else raise :class:`InputError` naming ``what``."""
    if not isinstance(value, str):
        raise InputError(f"{what} must be a string, got {value!r}")
    if not value and not empty:
        raise InputError(f"{what} must not be empty")
    if longest is not None and len(value) > longest:
        raise InputError(f"{what} has {len(value)} characters, more than the {longest} the "
                         "records keep")
    try:
        value.encode("utf-8")
    except UnicodeEncodeError:  # a lone surrogate, as JSON's \ud800 gives
        raise InputError(f"{what} {value!r} is not valid Unicode (a lone surrogate)") from None
    bad = next((c for c in value if (ord(c) < 0x20 and c != "\t") or ord(c) == 0x7F), None)
    if bad is not None:
        raise InputError(f"{what} {value!r} holds the control character {bad!r}")
    return value


def parse_problem(e: ValueError) -> str:
    """What a parser's ValueError says, for one line: Python's refusal of integers with
    more digits than :func:`sys.get_int_max_str_digits` ends by telling how to lift the
    limit, which is not the user's to do."""
    text = str(e)
    if "integer string conversion" in text:
        return f"an integer of more than {sys.get_int_max_str_digits()} digits"
    return text.splitlines()[0] if text else type(e).__name__


def counted(n: int, one: str, many: str | None = None) -> str:
    """``n`` and its noun, singular for exactly one: ``1 worker``, ``2 workers``, ``1 random
    body`` (``many`` where adding an s is not the plural)."""
    return f"{n} {one if n == 1 else many or one + 's'}"
