"""The configuration tree's machinery: every setting declared once, the rest derived.

Each table of an experiment file is a frozen dataclass, a *node*, whose fields are its
keys. A field's type hint says what its value may be (``int``, ``float``, ``str``,
``bool``, a ``Literal`` of choices, a tuple, another node), and :func:`setting` gives its
default, a one-line help and its bounds. From the fields alone come: checking when a
node is made (from a file or from Python), parsing with the full key path in every
error (``learning.bo.kapa: unknown key``), :func:`to_dict` / :func:`from_dict` for jobs
and the database, :func:`differences` for ``--resume``, :func:`to_toml` for
``tol config``, and the defaults and choices the command line shows.

Rules that join several fields of a node live in its ``check`` method, which raises
:class:`ConfigError` naming the key relative to the node; the parser puts the node's
path in front.
"""

from __future__ import annotations

import copy
import inspect
import math
import os
import shlex
import sys
import tomllib
import types
import typing
from collections.abc import Callable, Iterable
from dataclasses import MISSING, Field, dataclass, field, fields, is_dataclass
from functools import cache
from pathlib import Path
from typing import Any, Literal, TypeVar

from tol.core.errors import InputError
from tol.core.text import check_text, parse_problem

MAX_INTEGER = 2**63 - 1  # SQL's BIGINT and SQLite's INTEGER: the largest stored number or id
MAX_SEED = MAX_INTEGER  # numpy's SeedSequence takes any non-negative integer; SQL stores it

N = TypeVar("N", bound="Node")


class ConfigError(InputError):
    """A bad key or value; ``key`` is its dotted path, lengthened as the error rises."""

    def __init__(self, key: str, message: str) -> None:
        self.key, self.message = key, message
        super().__init__(f"{key}: {message}" if key else message)

    def under(self, prefix: str) -> ConfigError:
        if not prefix:
            return self
        return ConfigError(f"{prefix}.{self.key}" if self.key else prefix, self.message)


def setting(default: Any, help: str, *, low: float | None = None, high: float | None = None,
            positive: bool = False) -> Any:
    """A field of a node: its default, what it means (one line), its bounds.

    ``low``/``high`` are inclusive; ``positive`` means above zero. On a tuple they apply
    to every element. A node class as ``default`` makes a sub-table.
    """
    meta = {"help": help, "low": low, "high": high, "positive": positive}
    if isinstance(default, type):
        return field(default_factory=default, metadata=meta)
    if isinstance(default, list | dict | set):
        raise TypeError("settings are immutable: use a tuple")
    return field(default=default, metadata=meta)


def tables_after(after: str, tables: Iterable[tuple[str, type, str]]
                 ) -> Callable[[type[N]], type[N]]:
    """``@tables_after("budget", ...)`` on a node class: the class's own fields, and after
    the field ``after`` one sub-table per ``(name, node class, help)``, in that order; then
    the class as a frozen dataclass. A registry's parts bring their settings this way (the
    learners' ``[learning.X]``, the terrains' ``[world.X]``), so a new part's table is
    never typed into the tree by hand."""
    return fields_after(after, ((table, node, setting(node, help_text))
                                for table, node, help_text in tables))


def fields_after(after: str | None, extra: Iterable[tuple[str, Any, Any]]
                 ) -> Callable[[type[N]], type[N]]:
    """``@fields_after(name, ((field, type hint, setting(...)), ...))`` on a node class:
    its own fields, with ``extra`` after the field ``after`` (at the end: None); then the
    class as a frozen dataclass (see :func:`tables_after`)."""
    def make(cls: type[N]) -> type[N]:
        own = inspect.get_annotations(cls)
        fields_in_order: dict[str, Any] = {}
        for name in [*own, None]:
            if name is not None:
                fields_in_order[name] = own[name]
            if name == after:
                for extra_name, hint, value in extra:
                    fields_in_order[extra_name] = hint
                    setattr(cls, extra_name, value)
        cls.__annotations__ = fields_in_order
        return dataclass(frozen=True)(cls)
    return make


class Node:
    """A table of the configuration tree; checks and normalises its fields when made."""

    def __post_init__(self) -> None:
        for f in fields(self):  # type: ignore[arg-type]
            value = _convert(getattr(self, f.name), hints(type(self))[f.name], f.name)
            _check_bounds(value, f)
            object.__setattr__(self, f.name, value)
        self.check()

    def check(self) -> None:
        """Rules between the fields of this node (raise :class:`ConfigError`)."""


def hints(cls: type) -> dict[str, Any]:
    return _hints(cls)


@cache
def _hints(cls: type) -> dict[str, Any]:
    return typing.get_type_hints(cls)


def is_node(hint: Any) -> bool:
    return isinstance(hint, type) and issubclass(hint, Node) and is_dataclass(hint)


@cache
def keys_of(cls: type) -> frozenset[str]:
    """A node class's keys: its fields (class attributes such as ``RENAMED`` are none)."""
    return frozenset(f.name for f in fields(cls))  # type: ignore[arg-type]


def table_of(cls: type, key: str) -> type | None:
    """The node class of a key's sub-table, or None (a value, or no such key)."""
    hint = hints(cls).get(key) if key in keys_of(cls) else None
    return hint if is_node(hint) else None


# -- values -------------------------------------------------------------------------------

def _convert(value: Any, hint: Any, key: str) -> Any:
    """The value in its canonical form (floats as float, sequences as tuples), or raise."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if is_node(hint):
        if isinstance(value, hint):
            return value
        raise ConfigError(key, f"expected a {hint.__name__}, got {value!r}")
    if origin is Literal:
        if isinstance(value, str) and value in args:
            return value
        raise ConfigError(key, f"must be one of {', '.join(map(repr, args))}, got {value!r}")
    if origin in (typing.Union, types.UnionType):
        for option in args:
            try:
                return _convert(value, option, key)
            except ConfigError:
                continue
        raise ConfigError(key, f"expected {describe(hint)}, got {value!r}")
    if origin is dict:  # a free table (a user plug-in's options): TOML values, any keys
        if not isinstance(value, dict):
            raise ConfigError(key, f"expected a table, got {value!r}")
        return {str(k): _table_value(v, f"{key}.{k}") for k, v in value.items()}
    if origin is tuple:
        if not isinstance(value, list | tuple):
            raise ConfigError(key, f"expected {describe(hint)}, got {value!r}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_convert(v, args[0], key) for v in value)
        if len(value) != len(args):
            raise ConfigError(key, f"expected {describe(hint)}, got {value!r}")
        return tuple(_convert(v, a, key) for v, a in zip(value, args, strict=True))
    if hint is type(None):  # "not set" (Python only: TOML has no null)
        if value is None:
            return None
    elif hint is bool:
        if isinstance(value, bool):
            return value
    elif hint is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
    elif hint is float:
        if isinstance(value, int | float) and not isinstance(value, bool):
            try:
                number = float(value)
            except OverflowError:  # an integer beyond any float
                raise ConfigError(key, "must be a finite number, got a huge integer") from None
            if not math.isfinite(number):
                raise ConfigError(key, f"must be a finite number, got {value!r}")
            return number
    elif hint is str:
        if isinstance(value, str):
            try:
                return check_text(value, "the value", empty=True)
            except InputError as e:
                raise ConfigError(key, str(e)) from None
    else:  # pragma: no cover - a node declared with a type this module does not know
        raise TypeError(f"{key}: unsupported setting type {hint!r}")
    raise ConfigError(key, f"expected {describe(hint)}, got {value!r}")


def _table_value(value: Any, key: str) -> Any:
    """A value of a free table as plain TOML data (tables as dicts, arrays as lists)."""
    if isinstance(value, dict):
        return {str(k): _table_value(v, f"{key}.{k}") for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_table_value(v, key) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        raise ConfigError(key, f"must be a finite number, got {value!r}")
    if isinstance(value, bool | int | float | str):
        return value
    raise ConfigError(key, f"expected a TOML value, got {value!r}")


def describe(hint: Any) -> str:
    """What a type hint accepts, in words."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin is Literal:
        return " or ".join(map(repr, args))
    if origin in (typing.Union, types.UnionType):
        return " or ".join(describe(a) for a in args)
    if origin is dict:
        return "a table"
    if origin is tuple:
        if len(args) == 2 and args[1] is Ellipsis:
            return f"a list of {_plural(args[0])}"
        return f"a list of {len(args)} {_plural(args[0])}"
    return {bool: "true or false", int: "an integer", float: "a number", str: "a string",
            type(None): "nothing"}.get(hint, getattr(hint, "__name__", str(hint)))


def _plural(hint: Any) -> str:
    return {int: "integers", float: "numbers", str: "strings"}.get(hint, describe(hint))


def _check_bounds(value: Any, f: Field) -> None:
    low, high, positive = (f.metadata.get(k) for k in ("low", "high", "positive"))
    for v in value if isinstance(value, tuple) else (value,):
        if isinstance(v, bool) or not isinstance(v, int | float):
            continue
        if positive and not v > 0:
            raise ConfigError(f.name, f"must be positive, got {v!r}")
        if low is not None and v < low:
            raise ConfigError(f.name, f"must be at least {_number(low)}, got {v!r}")
        if high is not None and v > high:
            raise ConfigError(f.name, f"must be at most {_number(high)}, got {v!r}")


def _number(v: float) -> str:
    return "2**63 - 1" if v == MAX_SEED else f"{v:g}" if isinstance(v, float) else str(v)


def choices(cls: type, name: str) -> tuple[str, ...]:
    """The choices of a ``Literal`` field (for the CLI and for messages)."""
    hint = hints(cls)[name]
    for h in (hint, *typing.get_args(hint)):
        if typing.get_origin(h) is Literal:
            return typing.get_args(h)
    raise TypeError(f"{cls.__name__}.{name} is not a choice")


# -- the tree -----------------------------------------------------------------------------

def from_dict(cls: type[N], data: Any, where: str = "") -> N:
    """A node from plain data (a TOML table, a stored configuration); missing keys take
    their defaults, unknown ones are refused with their full path, renamed ones are read
    by their new name (:func:`renamed`)."""
    if not isinstance(data, dict):
        raise ConfigError(where, "expected a table")
    known = keys_of(cls)
    kwargs = {}
    for given, value in data.items():
        path = f"{where}.{given}" if where else str(given)
        key = renamed(cls, given, path)
        if key not in known:
            raise ConfigError(path, f"unknown key (known here: {', '.join(sorted(known))})")
        if key in kwargs:
            raise ConfigError(path, f"{key!r} is given twice: by its name and its old name")
        hint = hints(cls)[key]
        if is_node(hint) and isinstance(value, str) and hasattr(hint, "named"):
            value = to_dict(hint.named(value, path))  # a named profile: its whole table
        kwargs[key] = from_dict(hint, value, path) if is_node(hint) else value
    try:
        return cls(**kwargs)
    except ConfigError as e:
        raise e.under(where) from None


def renamed(cls: type, key: str, path: str = "") -> str:
    """A key by its name today: a node's ``RENAMED`` (old name -> new) is read as the new
    name, with a note, so that the files and commands an older tol wrote or printed still
    run and the reader learns the new name."""
    new = getattr(cls, "RENAMED", {}).get(key)
    if new is None:
        return key
    if path:
        sys.stderr.write(f"note: {path} is now {path.removesuffix(key)}{new}: read as such\n")
    return new


def current_key(cls: type, dotted: str, note: bool = True) -> str:
    """A dotted key with each renamed part by its name today (:func:`renamed`); parts
    past the tree's tables are left as they are, for the caller to refuse."""
    parts: list[str] = []
    node: type | None = cls
    for part in dotted.split("."):
        if node is not None:
            part = renamed(node, part, ".".join([*parts, part]) if note else "")
        parts.append(part)
        node = table_of(node, part) if node is not None else None
    return ".".join(parts)


def today_names(cls: type, data: Any) -> Any:
    """Plain data of a tree with every renamed key (each node's ``RENAMED``) by its name
    today, silently: for tol's own stored records, which are not files to mend (a file's
    old names are read with a note, :func:`renamed`)."""
    if not isinstance(data, dict):
        return data
    out = {}
    for given, value in data.items():
        key = getattr(cls, "RENAMED", {}).get(given, given)
        table = table_of(cls, key)
        out[key] = today_names(table, value) if table is not None else value
    return out


def to_dict(node: Node) -> dict[str, Any]:
    """Plain data (JSON and TOML types only): lists for tuples, dicts for sub-tables."""
    return {f.name: _plain(getattr(node, f.name)) for f in fields(node)}  # type: ignore[arg-type]


def _plain(value: Any) -> Any:
    if isinstance(value, Node):
        return to_dict(value)
    if isinstance(value, dict):
        return copy.deepcopy(value)
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    return value


def override(node: N, changes: dict[str, Any]) -> N:
    """A copy with dotted keys set (``{"learning.bo.kappa": 2.0}``), checked as a whole."""
    data = to_dict(node)
    for given, value in changes.items():
        if not all(given.split(".")):
            raise ConfigError(given, "not a key (empty part)")
        dotted = current_key(type(node), given)
        *parents, last = dotted.split(".")
        table = data
        for i, part in enumerate(parents):
            path = ".".join(parents[: i + 1])
            if part not in table:
                raise ConfigError(path, f"unknown key (known here: {', '.join(sorted(table))})")
            table = table[part]
            if not isinstance(table, dict):
                raise ConfigError(path, "is a value, not a table")
        if isinstance(table.get(last), dict) and not isinstance(value, str):
            raise ConfigError(dotted, "is a table: set its keys one by one (or name a "
                              "profile, where the table has them)")
        table[last] = value
    return from_dict(type(node), data)


# Settings from the environment: ``TOL_SET="learning.budget=6 learning.trial.duration=1"``
# sets these keys in every settings tree tol reads (files, defaults, the keys a command
# line typed), for the trees that have them: one way to shrink every command of a page.
SETTINGS_VARIABLE = "TOL_SET"


def environment_settings() -> dict[str, Any]:
    """The dotted keys and values of ``TOL_SET`` (shell words ``KEY=VALUE``, values in TOML
    syntax), empty when it is unset; a word that is not ``KEY=VALUE`` is refused."""
    text = os.environ.get(SETTINGS_VARIABLE, "")
    try:
        words = shlex.split(text)
    except ValueError as e:
        raise ConfigError(SETTINGS_VARIABLE, f"not shell words ({e})") from None
    out: dict[str, Any] = {}
    for word in words:
        key, sep, value = word.partition("=")
        if not sep or not key.strip():
            raise ConfigError(SETTINGS_VARIABLE, f"expected KEY=VALUE, got {word!r}")
        out[key.strip()] = parse_value(value.strip())
    return out


def as_run(command: str) -> str:
    """A command as it ran: under ``TOL_SET``, with it in front, since it set what ran (a
    printed command must do again what this one did)."""
    given = os.environ.get(SETTINGS_VARIABLE, "").strip()
    return f"{SETTINGS_VARIABLE}={shlex.quote(given)} {command}" if given else command


def has_key(cls: type, dotted: str) -> bool:
    """Whether a node class has this dotted key (or its old name), as a value or a
    table."""
    *parents, last = current_key(cls, dotted, note=False).split(".")
    for part in parents:
        table = table_of(cls, part)
        if table is None:
            return False
        cls = table
    return last in keys_of(cls)


def with_environment(node: N, scope: tuple[str, ...] = ()) -> N:
    """``node`` with the keys of ``TOL_SET`` that its tree has (and, with ``scope``, that
    start with one of its prefixes); the others are another tree's. A bad value is refused
    naming the variable and the key."""
    changes = {k: v for k, v in environment_settings().items()
               if has_key(type(node), k) and (not scope or k.startswith(scope))}
    if not changes:
        return node
    try:
        return override(node, changes)
    except ConfigError as e:
        raise ConfigError(f"{SETTINGS_VARIABLE} {e.key}", e.message) from None


def flatten(data: dict[str, Any], where: str = "") -> dict[str, Any]:
    """Dotted key -> value, for every leaf."""
    out: dict[str, Any] = {}
    for key, value in data.items():
        path = f"{where}.{key}" if where else key
        if isinstance(value, dict):
            out.update(flatten(value, path))
        else:
            out[path] = value
    return out


def fill_absent(data: dict[str, Any], implied: dict[str, Any]) -> dict[str, Any]:
    """A copy of stored data with each dotted key of ``implied`` that it lacks set to its
    implied value: for settings added after the data was written, the value that does what
    was done then (which need not be today's default)."""
    out = copy.deepcopy(data)
    for dotted, value in implied.items():
        *parents, last = dotted.split(".")
        table = out
        for part in parents:
            table = table.setdefault(part, {})
            if not isinstance(table, dict):
                break
        else:
            table.setdefault(last, value)
    return out


def differences(a: dict[str, Any], b: dict[str, Any]) -> list[str]:
    """The dotted keys whose values differ between two configurations (as plain data)."""
    fa, fb = flatten(a), flatten(b)
    return sorted(k for k in fa.keys() | fb.keys() if fa.get(k, MISSING) != fb.get(k, MISSING))


def default_of(cls: type, dotted: str) -> Any:
    """The default of a dotted key of a node class (what ``--help`` shows), read from its
    fields: the class itself is not made, so the checks of the whole (an experiment's: that
    its seed genomes build) cost a command's help nothing."""
    first, *rest = dotted.split(".")
    node = _field_default(cls, first)
    for part in rest:
        node = getattr(node, part)
    return _plain(node)


@cache
def _field_default(cls: type, name: str) -> Any:
    f = next(f for f in fields(cls) if f.name == name)
    return f.default_factory() if f.default is MISSING else f.default  # type: ignore[misc]


def field_of(cls: type, dotted: str) -> tuple[type, Field]:
    """The node class that holds a dotted key, and the key's field."""
    *parents, last = dotted.split(".")
    for part in parents:
        cls = hints(cls)[part]
    for f in fields(cls):
        if f.name == last:
            return cls, f
    raise KeyError(dotted)


# -- files ----------------------------------------------------------------------------------

def load_toml(path: str | Path, what: str = "experiment") -> dict[str, Any]:
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such {what} file")
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise InputError(f"{path}: not valid TOML ({e})") from None
    except ValueError as e:  # an integer longer than Python reads
        raise InputError(f"{path}: not valid TOML ({parse_problem(e)})") from None
    except RecursionError:
        raise InputError(f"{path}: TOML nested too deeply") from None


def load_with_table(path: str | Path, table: str, what: str) -> dict[str, Any]:
    """A file that must hold ``[table]`` (a comparison's, a study's); the table's ``name``
    defaults to the file's stem."""
    data = load_toml(path, what)
    if table not in data:
        raise InputError(f"{path}: needs a [{table}] table")
    if isinstance(data[table], dict) and not data[table].get("name"):
        data[table]["name"] = Path(path).stem
    return data


def in_file(path: str | Path, cls: type[N], data: dict[str, Any]) -> N:
    """``from_dict`` for data read from a file: errors name the file, then the key."""
    try:
        return with_environment(from_dict(cls, data))
    except ConfigError as e:
        raise InputError(f"{path}: {e}") from None


def to_toml(node: Node, comments: bool = False, skip: tuple[str, ...] = ()) -> str:
    """The node as a TOML document: keys first, then each sub-table as ``[a.b]``.

    With ``comments`` every key carries its help, and every table its docstring's first
    line: the template users copy. Parsing the output gives the same node.
    """
    lines: list[str] = []
    _toml_table(node, "", comments, lines)
    return "\n".join(lines).strip("\n") + "\n"


def _toml_table(node: Node, where: str, comments: bool, lines: list[str],
                skip: tuple[str, ...] = ()) -> None:
    subs = []
    body = []
    for f in fields(node):  # type: ignore[arg-type]
        if f.name in skip:
            continue
        value = getattr(node, f.name)
        if isinstance(value, Node | dict):
            subs.append((f, value))
            continue
        text = f"{f.name} = {toml_value(_plain(value))}"
        if comments:
            text = f"{text:<40} # {f.metadata['help']}"
        body.append(text)
    if where and (body or not subs):
        lines.append("")
        if comments and type(node).__doc__:
            lines.append(f"# {type(node).__doc__.strip().splitlines()[0]}")
        lines.append(f"[{where}]")
    lines.extend(body)
    for f, value in subs:
        path = f"{where}.{f.name}" if where else f.name
        if isinstance(value, dict):
            _toml_free_table(value, path, f.metadata["help"] if comments else "", lines)
        else:
            _toml_table(value, path, comments, lines)


def _toml_free_table(table: dict[str, Any], where: str, help: str, lines: list[str]) -> None:
    """A free table and its sub-tables (a plug-in's options)."""
    lines.append("")
    if help:
        lines.append(f"# {help}")
    lines.append(f"[{where}]")
    subs = {k: v for k, v in table.items() if isinstance(v, dict)}
    lines.extend(f"{_toml_key(k)} = {toml_value(v)}" for k, v in table.items() if k not in subs)
    for k, v in subs.items():
        _toml_free_table(v, f"{where}.{_toml_key(k)}", "", lines)


def _toml_key(key: str) -> str:
    """A bare key where TOML allows one, else a quoted one."""
    bare = key and all(c.isascii() and (c.isalnum() or c in "-_") for c in key)
    return key if bare else _toml_string(key)


def toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, str):
        return _toml_string(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"no TOML form for {v!r}")


def _toml_string(s: str) -> str:
    out = []
    for ch in s:
        if ch in '"\\':
            out.append("\\" + ch)
        elif ch == "\t" or (ord(ch) >= 0x20 and ord(ch) != 0x7F):
            out.append(ch)
        else:
            out.append(f"\\u{ord(ch):04x}")
    return '"' + "".join(out) + '"'


def parse_value(text: str) -> Any:
    """A value given on the command line (``--set key=VALUE``): TOML if it parses, else
    the plain string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text
    except ValueError as e:  # an integer longer than Python reads
        raise InputError(f"{text[:20]}...: {parse_problem(e)}") from None


def check_seed(name: str, value: int) -> None:
    """Seeds feed numpy's SeedSequence, which takes non-negative integers."""
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= MAX_SEED:
        raise InputError(f"{name} must be an integer from 0 to 2**63 - 1, got {value!r}")
