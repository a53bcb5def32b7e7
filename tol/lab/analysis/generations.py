"""An experiment's table per generation, as ``tol evolve`` and ``tol db summary`` print
it and ``tol report`` shows it: one definition of its columns for text and page alike."""

from __future__ import annotations

from typing import Any

from tol.sim.terrains import TERRAINS
from tol.trial.registry import TASKS

# (heading, the summary row's key, its text form, its width in the printed table)
COLUMNS = (("size", "size", "{}", 4), ("born", "born", "{}", 4), ("best", "best", "{:.3f}", 6),
           ("mean", "mean", "{:.3f}", 6), ("median", "median", "{:.3f}", 6),
           ("bodies", "distinct_bodies", "{}", 6), ("diversity", "diversity", "{:.2f}", 9))
# a MAP-Elites archive's: the share of its cells filled and its QD-score
ARCHIVE_COLUMNS = (("coverage", "coverage", "{:.1%}", 8), ("QD-score", "qd_score", "{:.2f}", 8))


def columns_of(result: dict[str, Any]) -> tuple[tuple[str, str, str, int], ...]:
    """The columns a summary has: the archive's too under MAP-Elites."""
    archive = bool(result["generations"]) and "coverage" in result["generations"][0]
    return COLUMNS + (ARCHIVE_COLUMNS if archive else ())


def _world(g: dict[str, Any]) -> str:
    return f"{g['world'].get('terrain', '')} ({g['world'].get('task', '')})"


def world_spans(result: dict[str, Any]) -> str:
    """The worlds of a :func:`tol.lab.analysis.summary`'s generations as runs of generations, as in
    "flat (directed) in generations 0-4, hills (directed) in 5-10"."""
    spans: list[list[Any]] = []  # [world, first, last]
    for g in result["generations"]:
        if spans and spans[-1][0] == _world(g):
            spans[-1][2] = g["generation"]
        else:
            spans.append([_world(g), g["generation"], g["generation"]])
    word = "blocks" if result["mode"] == "asynchronous" else "generations"
    parts = []
    for i, (world, first, last) in enumerate(spans):
        which = f"{first}-{last}" if last != first else str(first)
        parts.append(f"{world} in {word + ' ' if i == 0 else ''}{which}")
    return ", ".join(parts)


def generation_table(result: dict[str, Any]) -> tuple[list[str], list[list[str]]]:
    """Headings and cells of the per-generation table of a :func:`tol.db.summary`; the
    world column only where some generation is not the paper's flat ground and task."""
    blocks = result["mode"] == "asynchronous"  # populations after blocks of births
    worlds = any(g["world"].get("terrain", TERRAINS.default) != TERRAINS.default
                 or g["world"].get("task", TASKS.default) != TASKS.default
                 for g in result["generations"])
    columns = columns_of(result)
    head = ["block" if blocks else "generation", *(c[0] for c in columns)]
    rows = [[str(g["generation"]), *(fmt.format(g[key]) for _, key, fmt, _ in columns)]
            for g in result["generations"]]
    if worlds:
        head.append("world")
        for row, g in zip(rows, result["generations"], strict=True):
            row.append(_world(g))
    return head, rows


def format_summary(result: dict[str, Any]) -> str:
    """The summary as text: a line on the experiment, then the table."""
    blocks = result["mode"] == "asynchronous"
    last = result["generations_completed"] - 1
    span = f"blocks 0-{last}" if blocks else f"generations 0-{last}"
    lines = [f"experiment {result['experiment']} ({result['name']}, seed {result['seed']}): "
             f"{result['status']}, {span if last >= 0 else 'nothing recorded yet'}"]
    head, rows = generation_table(result)
    widths = [10, *(c[3] for c in columns_of(result)), 0]
    lines.append("  ".join(h.rjust(w) for h, w in zip(head, widths, strict=False)))
    lines.extend("  ".join(c.rjust(w) for c, w in zip(row, widths, strict=False))
                 for row in rows)
    if result.get("failed_individuals"):
        lines.append(f"{result['failed_individuals']} newborns could not learn")
    note = world_change_note(result)
    if note:
        lines.append(note)
    return "\n".join(lines)


def world_change_note(result: dict[str, Any]) -> str | None:
    """What a summary's fitness means when the world changed during the run, else None."""
    if result["mode"] == "asynchronous" or \
            len({str(g.get("world")) for g in result["generations"]}) < 2:
        return None
    if result.get("world_change") == "rescore":
        return ("the world changed: survivors were re-scored in each new world before "
                "selection (selection.world_change = 'rescore')")
    return ("the world changed: survivors kept the fitness of the world they learned in "
            "(selection.world_change = 'keep')")
