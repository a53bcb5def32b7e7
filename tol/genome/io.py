"""Genome files: a versioned JSON format, and loading any supported file.

The JSON holds ``format``, ``version``, ``name``, the ``modules`` (id, type,
orientation and any metadata) and the ``connections`` (parent, child, slot), in the
graph's own order, so a genome round-trips unchanged.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

import networkx as nx

from tol.core.errors import InputError
from tol.core.shipped import GENOMES, find, names
from tol.core.text import parse_problem
from tol.core.writing import write_atomic
from tol.genome.checks import GenomeError, validate
from tol.genome.graph import module_stats

FORMAT = "tol-genome"
VERSION = 1
_NODE_KEYS = ("type", "orientation")


def genome_to_dict(g: nx.DiGraph) -> dict[str, Any]:
    """The JSON-ready form of a genome (validation is the caller's business)."""
    modules = []
    for n, data in g.nodes(data=True):
        entry = {"id": n, "type": data["type"], "orientation": data.get("orientation", 0)}
        entry.update({k: v for k, v in data.items() if k not in _NODE_KEYS})
        modules.append(entry)
    connections = [{"parent": u, "child": v, "slot": d["slot"]} for u, v, d in g.edges(data=True)]
    return {
        "format": FORMAT,
        "version": VERSION,
        "name": g.graph.get("name", "robot"),
        "modules": modules,
        "connections": connections,
    }


def genome_from_dict(data: Any, max_modules: int | None = None) -> nx.DiGraph:
    """Parse and validate a genome from its JSON form."""
    if not isinstance(data, dict):
        raise GenomeError("genome file must hold a JSON object")
    if data.get("format") != FORMAT:
        raise GenomeError(f"not a tol genome: 'format' is {data.get('format')!r}, "
                          f"expected {FORMAT!r}")
    if type(data.get("version")) is not int or data["version"] != VERSION:  # not true, 1.0
        raise GenomeError(f"genome format version {data.get('version')!r} is not supported "
                          f"(this tol reads version {VERSION})")
    if not isinstance(data.get("name", "robot"), str):
        raise GenomeError(f"the genome's 'name' must be a string, got {data['name']!r}")
    modules, connections = data.get("modules"), data.get("connections")
    if not isinstance(modules, list) or not isinstance(connections, list):
        raise GenomeError("genome needs a 'modules' list and a 'connections' list")
    g = nx.DiGraph(name=data.get("name", "robot"))
    for i, m in enumerate(modules):
        if not isinstance(m, dict) or not isinstance(m.get("id"), str):
            raise GenomeError(f"modules[{i}] needs a string 'id'")
        if m["id"] in g:
            raise GenomeError(f"module {m['id']!r} appears twice")
        attrs = {k: v for k, v in m.items() if k != "id"}
        attrs.setdefault("orientation", 0)
        g.add_node(m["id"], **attrs)
    for i, c in enumerate(connections):
        if not isinstance(c, dict) or not {"parent", "child", "slot"} <= c.keys():
            raise GenomeError(f"connections[{i}] needs 'parent', 'child' and 'slot'")
        for end in ("parent", "child"):
            if not isinstance(c[end], str) or c[end] not in g:
                raise GenomeError(f"connections[{i}]: unknown {end} module {c[end]!r}")
        if g.has_edge(c["parent"], c["child"]):
            raise GenomeError(f"connections[{i}]: {c['parent']!r} -> {c['child']!r} appears twice")
        g.add_edge(c["parent"], c["child"], slot=c["slot"])
    return validate(g) if max_modules is None else validate(g, max_modules)


def revolve_genome(text: str, path: str | Path) -> nx.DiGraph:
    """A genome from the text of a Revolve YAML file; errors name the file."""
    from tol.genome.revolve import genome_from_revolve_text

    try:
        return genome_from_revolve_text(text, name=Path(path).stem)
    except GenomeError as e:
        raise GenomeError(f"{path}: {e}") from None
    except ValueError as e:  # YAML's integers: one longer than Python reads
        raise GenomeError(f"{path}: not a Revolve body ({parse_problem(e)})") from None


def read_revolve(path: str | Path) -> nx.DiGraph:
    """A genome from a Revolve YAML file of any name; one line naming the file if it is
    missing, not text or not a Revolve body."""
    src = Path(path)
    if not src.is_file():
        raise InputError(f"{src}: no such file")
    try:
        return revolve_genome(src.read_text(encoding="utf-8"), src)
    except UnicodeDecodeError:
        raise InputError(f"{src}: not a text file") from None
    except InputError as e:
        raise InputError(e if str(src) in str(e) else f"{src}: {e}") from None


def save_genome(g: nx.DiGraph, path: str | Path) -> Path:
    """Write a validated genome as JSON (atomically: no half-written file is left)."""
    validate(g)
    return write_atomic(path, json.dumps(genome_to_dict(g), indent=2) + "\n")


def find_genome(name_or_path: str | Path) -> Path:
    """A genome file, or a genome's name: ``NAME`` or ``NAME.json`` in the working
    directory, else the shipped one (``spider9``)."""
    found = find(name_or_path, GENOMES, ".json")
    if found is None:
        raise GenomeError(f"{name_or_path}: no such genome file (shipped: "
                          f"{', '.join(names(GENOMES, '.json'))})")
    return found


def load_genome(name_or_path: str | Path) -> nx.DiGraph:
    """Read a genome from a tol JSON file or a Revolve YAML file, or by name as
    :func:`find_genome` finds it (``load_genome("spider9")``)."""
    path = find_genome(name_or_path)
    text = path.read_text(encoding="utf-8", errors="replace")
    if path.suffix.lower() in (".yaml", ".yml"):
        return revolve_genome(text, path)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise GenomeError(f"{path}: not valid JSON ({e.msg} at line {e.lineno})") from None
    except ValueError as e:  # an integer longer than Python reads
        raise GenomeError(f"{path}: not a genome ({parse_problem(e)})") from None
    except RecursionError:  # the parser's depth limit: no genome nests like that
        raise GenomeError(f"{path}: JSON nested too deeply to be a genome") from None
    try:
        return genome_from_dict(data)
    except GenomeError as e:
        raise GenomeError(f"{path}: {e}") from None


def genome_hash(g: nx.DiGraph) -> str:
    """Identity of a body plan: its modules and connections, whatever its name."""
    graph = genome_to_dict(g)
    graph.pop("name", None)
    return hashlib.sha256(json.dumps(graph, sort_keys=True).encode()).hexdigest()


def genome_facts(g: nx.DiGraph) -> dict[str, Any]:
    """What the store keeps of a genome (its identity, name, graph and module counts),
    computed here and handed to :meth:`tol.db.session.Database.genome_id`, so that the
    records need not know what a genome is."""
    stats = module_stats(g)
    return {"hash": genome_hash(g), "name": str(g.graph.get("name", "robot")),
            "graph": genome_to_dict(g), "modules": stats["modules"], "hinges": stats["hinges"],
            "bricks": stats["bricks"], "counts": stats["counts"]}
