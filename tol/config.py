"""Checking experiment files (TOML): unknown keys and wrong types are refused by name.

A schema maps each key to the type it must have (or a tuple of types); a nested
dict is a sub-table. The first problem found is raised as InputError naming the key
path, e.g. ``population.size: expected an integer, got "ten"``.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any

from tol.errors import InputError

_NAMES = {int: "an integer", float: "a number", str: "a string", bool: "true or false",
          list: "a list"}


def load_toml(path: str | Path) -> dict[str, Any]:
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such experiment file")
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise InputError(f"{path}: not valid TOML ({e})") from None


def check(data: dict[str, Any], schema: dict[str, Any], where: str = "") -> dict[str, Any]:
    """Validate ``data`` against ``schema``; returns ``data``."""
    for key, value in data.items():
        name = f"{where}{key}"
        if key not in schema:
            known = ", ".join(sorted(schema))
            raise InputError(f"unknown key {name!r} (known here: {known})")
        expected = schema[key]
        if isinstance(expected, dict):
            if not isinstance(value, dict):
                raise InputError(f"{name}: expected a table")
            check(value, expected, f"{name}.")
            continue
        types = expected if isinstance(expected, tuple) else (expected,)
        if not _is(value, types):
            want = " or ".join(_NAMES.get(t, t.__name__) for t in types)
            raise InputError(f"{name}: expected {want}, got {value!r}")
    return data


def _is(value: Any, types: tuple[type, ...]) -> bool:
    for t in types:
        if t is float and isinstance(value, int | float) and not isinstance(value, bool):
            return True
        if t is int and isinstance(value, int) and not isinstance(value, bool):
            return True
        if t not in (int, float) and isinstance(value, t):
            return True
    return False


MAX_SEED = 2**63 - 1


def check_seed(name: str, value: int) -> None:
    """Seeds feed numpy's SeedSequence, which takes non-negative integers."""
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= MAX_SEED:
        raise InputError(f"{name} must be an integer from 0 to 2**63 - 1, got {value!r}")


def positive(name: str, value: float, allow_zero: bool = False) -> None:
    if not math.isfinite(value) or value < 0 or (value == 0 and not allow_zero):
        raise InputError(f"{name} must be {'non-negative' if allow_zero else 'positive'}, "
                         f"got {value}")
