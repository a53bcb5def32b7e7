"""Module kinds of the user's own, named in a file: ``[body] kinds = ["heavy:HEAVY"]``.

A kind is a :class:`~tol.genome.modules.ModuleKind` in a module of the user's; naming it
in an experiment, comparison or learning file registers it wherever that file (or a run
stored from it) is read: in the command that reads it, in every worker that learns from
it, and in every later command that reads the runs stored from it (``tol db best``,
``tol simulate`` on an exported file). The kind is recorded with its code's hash and its
numbers (sizes, masses, slots), and checked like every other part of the user's.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

from tol.core.errors import InputError
from tol.core.registry import USER_NAME
from tol.core.settings import ConfigError, Node, setting
from tol.genome.modules import KINDS, ModuleKind, register_kind


@dataclass(frozen=True)
class BodyConfig(Node):
    """The modules bodies are made of: tol's own kinds and any of yours."""

    kinds: tuple[str, ...] = setting((), "module kinds of your own: 'module:NAME' of a "
                                     "ModuleKind, registered before any genome is read")

    def check(self) -> None:
        for i, name in enumerate(self.kinds):
            if not USER_NAME.match(name):
                raise ConfigError(f"kinds[{i}]", f"{name!r} is not module:NAME")
            try:
                load_kind(name)
            except InputError as e:
                raise ConfigError(f"kinds[{i}]", str(e)) from None


def load_kind(name: str) -> tuple[ModuleKind, dict[str, Any]]:
    """The kind ``module:NAME`` points at, registered, and its record: where its code came
    from and its numbers."""
    kind, source = KINDS.resolve(name)
    register_kind(kind)
    return kind, {**source.to_dict(), "numbers": _plain(asdict(kind))}


def kind_sources(body: BodyConfig) -> dict[str, dict[str, Any]]:
    """The record of each kind of ``body``, by ``kind NAME``."""
    out = {}
    for name in body.kinds:
        kind, record = load_kind(name)
        out[f"kind {kind.name}"] = record
    return out


def _plain(value: Any) -> Any:
    if isinstance(value, tuple | list):
        return [_plain(v) for v in value]
    return value
