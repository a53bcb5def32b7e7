"""Entry point of the ``tol`` console script."""

from __future__ import annotations

import errno
import importlib
import os
import signal
import sys

from tol import __version__
from tol.cli.commands import COMMANDS
from tol.cli.common import Parser
from tol.core.errors import InputError, MachineError
from tol.core.settings import SETTINGS_VARIABLE
from tol.core.streams import Redacting, printable_output


def build_parser(only: str | None = None) -> Parser:
    """The command line; with ``only`` (a command's name, or "" for none) every other
    command is a name and its line of help, its module not loaded: ``tol CMD`` loads CMD's
    alone, ``tol --help`` none."""
    parser = Parser(prog="tol", description="The Triangle of Life: modular robots that evolve "
                    "in body and brain and learn to walk towards a target.")
    parser.add_argument("--version", action="version", version=f"tol {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND",
                                parser_class=Parser)
    wanted = None if only is None else COMMANDS[only][0] if only else ""
    for name, (module, help) in COMMANDS.items():  # in the table's order
        if name in sub.choices:  # a module that builds several commands built this one
            continue
        if wanted is None or module == wanted:
            importlib.import_module(module).register(sub)
        else:
            sub.add_parser(name, help=help)
    return parser


def _command_named(argv: list[str]) -> str:
    """The command the arguments name (their first word that is not an option), or ""."""
    first = next((word for word in argv if not word.startswith("-")), "")
    return first if first in COMMANDS else ""


STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def _stop(signum: int, frame: object) -> None:
    """Ctrl-C and SIGTERM stop a command alike (runs marked interrupted, the resume command
    printed), once: from the first on, both are ignored, so that a second one (a second
    Ctrl-C, a signal to the whole process group) cannot break off the clean-up, or
    Python's own at exit, with a traceback. Only in the process that ran main: a worker
    process forked from it dies of the signal, quietly."""
    if os.getpid() != _MAIN_PID:
        signal.signal(signum, signal.SIG_DFL)
        os.kill(os.getpid(), signum)
        return
    for s in STOP_SIGNALS:
        signal.signal(s, signal.SIG_IGN)
    _STOPPED.append(signum)
    raise KeyboardInterrupt


_STOPPED: list[int] = []  # the stop signals that came (one at most: then they are ignored)


_MAIN_PID = os.getpid()


def main(argv: list[str] | None = None) -> int:
    """The ``tol`` command; ``argv`` None: this process is the command (the console
    script, ``python -m tol.cli.main``), else a caller's (a test's) own arguments."""
    global _MAIN_PID
    _MAIN_PID = os.getpid()
    _STOPPED.clear()
    previous = {s: signal.signal(s, _stop) for s in STOP_SIGNALS}
    try:
        return _run(argv)
    except KeyboardInterrupt:  # before a command could handle it (e.g. during imports)
        sys.stderr.write("tol: interrupted\n")
        return 130
    finally:
        if argv is None:  # the process ends with its status decided: nothing may stop that
            for s in STOP_SIGNALS:
                signal.signal(s, signal.SIG_IGN)
        elif signal.getsignal(signal.SIGINT) is _stop:  # no stop came: the caller's again
            for s, handler in previous.items():
                signal.signal(s, handler)


def _run(argv: list[str] | None) -> int:
    printable_output()
    out, err = sys.stdout, sys.stderr
    sys.stdout, sys.stderr = Redacting(out), Redacting(err)  # no password in any output
    try:
        return _command(argv)
    finally:
        sys.stdout, sys.stderr = out, err


def _command(argv: list[str] | None) -> int:
    words = sys.argv[1:] if argv is None else argv
    args = build_parser(_command_named(words)).parse_args(argv)
    try:
        if os.environ.get(SETTINGS_VARIABLE) and getattr(args, "takes_settings", False):
            from tol.lab.settings_files import environment_note

            note = environment_note()
            if note:
                sys.stderr.write(f"{note}\n")
        if getattr(args, "accept_changed_code", False):
            from tol.core.provenance import accepting_changed_code

            with accepting_changed_code():
                code = args.func(args)
        else:
            code = args.func(args)
    except BrokenPipeError:  # pragma: no cover - e.g. piped into head
        return 0
    except InputError as e:
        sys.stderr.write(f"tol: error: {e}\n")
        return 2
    except MachineError as e:
        sys.stderr.write(f"tol: error: {e}\n")
        return 1
    except OSError as e:  # an output that cannot be written, a device that is not there
        where = f": {e.filename}" if getattr(e, "filename", None) else ""
        sys.stderr.write(f"tol: error: {e.strerror or e}{where}\n")
        return 1 if e.errno == errno.ENOSPC else 2  # a full disk is not the input's fault
    except Exception as e:
        if _STOPPED:  # a stop inside an import: the extension made it an ImportError
            raise KeyboardInterrupt from None
        from tol.db.session import database_fault

        fault = database_fault(e)
        if fault is None:
            raise
        message, status = fault
        sys.stderr.write(f"tol: error: {message}\n")
        return status
    return code or 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
