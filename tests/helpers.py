"""Helpers several test modules share: a tiny experiment file and what its database
holds, a genome two sessions add at once, the numeric keys of a settings tree, a genome
document with a hinge renamed, the house's import graph. (Running tol itself:
tests/cli.py; faults: tests/faults.py.)"""

from __future__ import annotations

import ast
import sqlite3
from pathlib import Path

from tests.cli import ROOT, tiny_experiment

TINY = tiny_experiment("tiny", seed=5, generations=2, size=4, initial=("spider9", "gecko7"),
                       random_modules=(5, 9), budget=10, switch_after=6)


def experiment_file(tmp_path, workers=1, extra="", name="tiny.toml"):
    path = tmp_path / name
    path.write_text(TINY.replace("workers = 1", f"workers = {workers}") + extra)
    return path


def individuals(db_path):
    """Everything about each individual, by key (database ids follow arrival order)."""
    with sqlite3.connect(db_path) as con:
        return con.execute(
            "SELECT i.key, i.fitness, i.weights, g.hash, p1.key, p2.key, i.born, i.died,"
            " i.status FROM individuals i JOIN genomes g ON g.id = i.genome_id"
            " LEFT JOIN individuals p1 ON p1.id = i.parent1_id"
            " LEFT JOIN individuals p2 ON p2.id = i.parent2_id ORDER BY i.key").fetchall()


def final_population(db_path):
    with sqlite3.connect(db_path) as con:
        return con.execute(
            "SELECT i.key, i.fitness FROM population p JOIN individuals i ON"
            " i.id = p.individual_id WHERE p.generation = (SELECT MAX(generation) FROM"
            " population) ORDER BY i.key").fetchall()


def genome_added_twice(url) -> tuple[int, int, int]:
    """A genome that two sessions both found missing: each adds it; the ids each got and
    the rows there are."""
    from sqlalchemy import func, select

    from tol.db.models import GenomeRecord
    from tol.db.session import open_database
    from tol.genome.io import genome_facts, load_genome

    db = open_database(url)
    g = load_genome("gecko7")
    try:
        with db.session() as first:
            a = db.add_genome(first, genome_facts(g))
            first.commit()
        with db.session() as second:  # came second: its insert finds the row there
            b = db.add_genome(second, genome_facts(g))
            second.commit()
            rows = second.scalar(select(func.count()).select_from(GenomeRecord))
    finally:
        db.close()
    return a, b, rows


def numeric_keys(cls: type, where: str = "") -> list[tuple[str, type]]:
    """Every numeric key of a configuration tree (numbers, lists of numbers), dotted."""
    from dataclasses import fields

    from tol.core.settings import hints, is_node

    out = []
    for f in fields(cls):
        hint = hints(cls)[f.name]
        key = f"{where}.{f.name}" if where else f.name
        if is_node(hint):
            out += numeric_keys(hint, key)
            continue
        numbers = [h for h in (hint, *getattr(hint, "__args__", ())) if h in (int, float)]
        if numbers:
            out.append((key, numbers[0]))
    return out


def renamed_hinge(new: str):
    def change(doc: dict) -> None:
        old = next(m["id"] for m in doc["modules"] if m["type"] == "hinge")
        for m in doc["modules"]:
            m["id"] = new if m["id"] == old else m["id"]
        for c in doc["connections"]:
            for end in ("parent", "child"):
                c[end] = new if c[end] == old else c[end]
    return change


def imports(root: Path = ROOT) -> dict[str, set[str]]:
    """Every module of tol and the tol modules it imports (lazy imports inside functions
    too; those under ``if TYPE_CHECKING`` not, since they never run)."""
    modules = {}
    for f in (root / "tol").rglob("*.py"):
        parts = list(f.relative_to(root).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        modules[".".join(parts)] = f
    edges: dict[str, set[str]] = {m: set() for m in modules}
    for m, f in modules.items():
        tree = ast.parse(f.read_text())
        skipped = {id(n) for node in ast.walk(tree) if isinstance(node, ast.If)
                   and "TYPE_CHECKING" in ast.unparse(node.test) for b in node.body
                   for n in ast.walk(b)}
        for node in ast.walk(tree):
            if id(node) in skipped:
                continue
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [f"{node.module}.{a.name}" for a in node.names] + [node.module] \
                if isinstance(node, ast.ImportFrom) and node.module else []
            for name in names:
                while name and name not in modules:
                    name = name.rpartition(".")[0]
                # a package's face counts too: what it re-exports is that package's
                if name and name != m:
                    edges[m].add(name)
    return edges


def house(root: Path = ROOT) -> str:
    """The house drawn: each package of ``tol`` on its floor (one above the highest it
    imports; the kernel is floor 0) with the packages it imports, as a Markdown table.
    CONTRIBUTING.md shows it; a test keeps that copy equal to this."""
    edges: dict[str, set[str]] = {}
    for m, targets in imports(root).items():
        package = ".".join(m.split(".")[:2])
        edges.setdefault(package, set()).update(
            ".".join(t.split(".")[:2]) for t in targets)
    edges = {p: {t for t in ts if t != p and t != "tol"} for p, ts in edges.items()
             if p != "tol"}
    floors: dict[str, int] = {}

    def floor(p: str) -> int:
        if p not in floors:
            floors[p] = 1 + max((floor(t) for t in edges.get(p, ())), default=-1)
        return floors[p]

    rows = sorted(edges, key=lambda p: (floor(p), p))
    lines = ["| floor | package | imports |", "|---|---|---|"]
    lines += [f"| {floor(p)} | `{p}` | {', '.join(sorted(t.split('.')[1] for t in edges[p]))} |"
              for p in rows]
    return "\n".join(lines) + "\n"
