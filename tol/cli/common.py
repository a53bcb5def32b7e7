"""Helpers shared by the subcommands."""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import typing
from typing import Any

from tol.core.settings import (
    MAX_INTEGER,
    ConfigError,
    N,
    as_run,
    choices,
    default_of,
    field_of,
    hints,
    override,
    parse_value,
    toml_value,
    with_environment,
)
from tol.core.text import parse_problem


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr and exit status 2, and whose
    integers (``type=int``: ids, counts, seeds) are ones a database can hold."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.register("type", int, integer)

    def error(self, message: str) -> None:  # type: ignore[override]
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(2)


def integer(text: str) -> int:
    """A command-line integer: decimal, within SQL's 64-bit range (an id beyond it names
    no row, and SQLite cannot even compare with it), so that no later stage overflows."""
    try:
        value = int(text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(f"not an integer: {_shown(text)} "
                                          f"({parse_problem(e)})") from None
    if not -MAX_INTEGER <= value <= MAX_INTEGER:
        raise argparse.ArgumentTypeError(f"{_shown(text)} is beyond the integers a database "
                                          "holds (at most 2**63 - 1)")
    return value


def _shown(text: str) -> str:
    """A value for a message, shortened when long."""
    return repr(text) if len(text) <= 40 else f"{text[:20]!r}... ({len(text)} characters)"


def add_setting(p: argparse.ArgumentParser, flag: str, root: type, key: str,
                from_file: bool = False, **kw: Any) -> None:
    """An option that sets ``key`` of the configuration tree ``root``: its type, choices,
    help and shown default all come from the tree. The option's own default is None, so
    that only what the user typed overrides a file or the tree."""
    cls, f = field_of(root, key)
    hint = hints(cls)[f.name]
    options = [h for h in typing.get_args(hint) if h is not type(None)]
    if type(None) in typing.get_args(hint) and len(options) == 1:
        hint = options[0]  # an optional value: the option gives the value
    try:
        kw.setdefault("choices", choices(cls, f.name))
    except TypeError:
        if hint in (int, float, str):
            kw.setdefault("type", hint)
            kw.setdefault("metavar", {int: "N", float: "X", str: "TEXT"}[hint])
    default = default_of(root, key)
    default = "unset" if default is None else toml_value(default)
    shown = f"the file's {key}, else {default}" if from_file else f"default: {default}"
    action = p.add_argument(flag, default=None, help=f"{kw.pop('help', f.metadata['help'])} "
                            f"({shown})", **kw)
    # what the option sets, for the test that walks every option's default
    action.setting, action.root = key, root  # type: ignore[attr-defined]


class _Renamed(argparse.Action):
    """An option's old name, out of the help: still read, with a note naming the new one,
    so that the commands an older tol printed still run."""

    def __init__(self, option_strings: list[str], dest: str, new: str, **kw: Any) -> None:
        super().__init__(option_strings, dest, **kw)
        self.new = new

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: Any, option_string: str | None = None) -> None:
        sys.stderr.write(f"note: {option_string} is now {self.new}: read as such\n")
        setattr(namespace, self.dest, values)


def add_renamed(p: argparse.ArgumentParser, old: str, new: str) -> None:
    """``old``, the former name of the option ``new`` (added before), read as ``new``."""
    action = p._option_string_actions[new]
    p.add_argument(old, dest=action.dest, type=action.type, choices=action.choices,
                   metavar=action.metavar, default=None, help=argparse.SUPPRESS,
                   action=_Renamed, new=new)


# Where the jobs run, on every command that runs them through an executor.
EXECUTION_FLAGS = {"--workers": "execution.workers", "--executor": "execution.engine",
                   "--address": "execution.address"}


def add_execution_options(p: argparse.ArgumentParser, root: type) -> None:
    for flag, key in EXECUTION_FLAGS.items():
        add_setting(p, flag, root, key, from_file=True,
                    **({"metavar": "ADDRESS"} if flag == "--address" else {}))


def add_set_option(p: argparse.ArgumentParser, what: str, scope: tuple[str, ...] = (),
                   example: str = "learning.bo.kappa=2.0") -> None:
    """``--set KEY=VALUE``: any key of ``what``; with ``scope`` (key prefixes such as
    ``world.``) a key outside it is refused, since the command would ignore it."""
    within = f" ({_keys(scope)})" if scope else ""
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help=f"set any key of the {what}{within} (e.g. {example}); repeatable")
    p.set_defaults(set_scope=scope, takes_settings=True)


def _keys(scope: tuple[str, ...]) -> str:
    """Key prefixes as help shows them: ``world.*``, or a single key as it is."""
    return ", ".join(k + "*" if k.endswith(".") else k for k in scope)


def settings_given(args: argparse.Namespace, flags: dict[str, str],
                   sets: bool = True) -> dict[str, Any]:
    """The tree keys set on the command line: the flags typed, then (with ``sets``) every
    ``--set``."""
    out = {}
    for flag, key in flags.items():
        value = getattr(args, flag.lstrip("-").replace("-", "_"))
        if value is not None:
            out[key] = value
    scope = getattr(args, "set_scope", ())
    for item in getattr(args, "set", []) if sets else []:
        key, sep, text = item.partition("=")
        if not sep or not key.strip():
            raise ConfigError("--set", f"expected KEY=VALUE, got {item!r}")
        if scope and not key.strip().startswith(scope):
            raise ConfigError("--set", f"{key.strip()} is not a key this command uses (it "
                              f"takes {_keys(scope)})")
        out[key.strip()] = parse_value(text.strip())
    return out


def configured(node: N, args: argparse.Namespace, flags: dict[str, str],
               extra: dict[str, Any] | None = None, sets: bool = True) -> N:
    """``node`` with the keys that these flags (and ``--set`` with ``sets``, and ``extra``)
    gave on the command line, then those of ``TOL_SET`` that it takes (they shrink a run
    whatever was typed); a bad value is reported by the flag the user typed."""
    typed = settings_given(args, flags, sets=False)
    try:
        node = override(node, {**settings_given(args, flags, sets), **(extra or {})})
    except ConfigError as e:
        named = [f for f, k in flags.items() if k == e.key and k in typed]
        if named:
            raise ConfigError(named[0], e.message) from None
        raise
    return with_environment(node, getattr(args, "set_scope", ()))


def add_database(p: argparse.ArgumentParser) -> None:
    """DB, the one positional every command that reads stored results takes."""
    p.add_argument("db", metavar="DB", help="the database: a SQLite file (database/quick.db) "
                                            "or a URL (postgresql://user@host/name)")


def add_experiment_option(p: argparse.ArgumentParser) -> None:
    """``--experiment ID``: which experiment of a database (default: the latest)."""
    p.add_argument("--experiment", type=int, default=None, metavar="ID",
                   help="the experiment's id in the database (default: the latest)")


def add_json_option(p: argparse.ArgumentParser, what: str = "one JSON object") -> None:
    """``--json``: print ``what`` instead of text, for scripts."""
    p.add_argument("--json", action="store_true", help=f"print {what} instead of text")


def add_replace_results_option(p: argparse.ArgumentParser) -> None:
    """``--replace-results``: write over a results folder that a git checkout tracks."""
    p.add_argument("--replace-results", action="store_true",
                   help="write the report although its folder holds committed results (the "
                        "shipped files' default inside a clone); without it that is refused")


def add_accept_option(p: argparse.ArgumentParser) -> None:
    """``--accept-changed-code``: go on with stored runs or a replay file whose user code
    changed since, recording the new code beside the old, instead of being refused."""
    p.add_argument("--accept-changed-code", action="store_true",
                   help="go on although code of yours changed since the stored runs (or the "
                        "file) were made: said in a line, the new code recorded beside the "
                        "old; without it such a change is refused")


def effect_size(text: str) -> float:
    """An A12 effect size for ``--power``: a number in (0.5, 1]."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not 0.5 < value <= 1.0:
        raise argparse.ArgumentTypeError(f"an effect size A12 lies in (0.5, 1], not {text}")
    return value


def add_power_option(p: argparse.ArgumentParser) -> None:
    """``--power A12``: how many seeds per arm a rank test needs to decide that effect."""
    from tol.lab.analysis import ALPHA, POWER

    p.add_argument("--power", type=effect_size, metavar="A12", default=None,
                   help="only say how many seeds per arm a two-sided Mann-Whitney test at "
                        f"{ALPHA:g} needs to decide an effect of this A12 (0.56 small, 0.64 "
                        f"medium, 0.71 large) with probability {POWER:g}; runs nothing")


def power_line(effect_a12: float) -> str:
    """What ``--power`` prints."""
    from tol.lab.analysis import ALPHA, POWER
    from tol.lab.analysis.statistics import seeds_needed

    n = seeds_needed(effect_a12)
    need = f"{n} seeds per arm" if n is not None else "more than 100 seeds per arm"
    return (f"an effect of A12 = {effect_a12:g} needs {need} (two-sided Mann-Whitney test "
            f"at {ALPHA:g}, power {POWER:g}; simulated with normal arms)")


def interrupted(*extra: str) -> int:
    """Say that a long command stopped and the command that goes on (this one, with
    ``extra`` arguments); returns the exit status of an interrupt."""
    again = ["tol", *sys.argv[1:], *(a for a in extra if a not in sys.argv)]
    sys.stderr.write(f"interrupted: continue with {as_run(shlex.join(again))}\n")
    return 130


def print_json(obj: Any) -> None:
    json.dump(obj, sys.stdout, indent=2, default=_default)
    sys.stdout.write("\n")


def _default(o: Any) -> Any:
    try:
        import numpy as np

        if isinstance(o, np.generic):
            return o.item()
        if isinstance(o, np.ndarray):
            return o.tolist()
    except ImportError:  # pragma: no cover
        pass
    raise TypeError(f"{type(o).__name__} is not JSON serialisable")
