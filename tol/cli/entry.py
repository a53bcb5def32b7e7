"""The ``tol`` console script: a stop (Ctrl-C, SIGTERM) is held from the first instant.

Importing the command line and its libraries takes a moment, and a ``KeyboardInterrupt``
raised inside an extension module's initialisation comes out as an ``ImportError`` or a
traceback. So while the commands are imported a stop is only noted, and then ends tol as
every interrupt does: one line, exit status 130.
"""

from __future__ import annotations

import signal
import sys

STOPS = (signal.SIGINT, signal.SIGTERM)
_noted: list[int] = []


def _note(signum: int, frame: object) -> None:
    _noted.append(signum)


def main() -> int:
    for s in STOPS:
        signal.signal(s, _note)
    from tol.cli.main import main as command  # imports, with stops held

    if _noted:
        sys.stderr.write("tol: interrupted\n")
        return 130
    return command()
