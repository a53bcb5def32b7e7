"""An ancestry drawn: one row per generation (newest at the top), nodes coloured by
learned fitness, edges from parent to child.

The figure is a matplotlib ``Figure`` of its own, not pyplot's, so drawing it never
switches the backend of a notebook that calls it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import networkx as nx
import numpy as np
from matplotlib.figure import Figure

from tol.core.writing import atomic_path


def lineage_figure(tree: dict[str, Any]) -> Figure:
    """The ancestry of ``tree`` (as :func:`tol.lab.analysis.queries.lineage` returns it)."""
    g = nx.DiGraph()

    stack = [tree]
    while stack:  # iterative: any depth of ancestry
        n = stack.pop()
        if n.get("missing"):  # a parent not in the database: one generation above its child
            continue
        g.add_node(n["id"], key=n["key"], generation=n["generation"], fitness=n["fitness"])
        for p in n["parents"]:
            if p.get("missing"):
                g.add_node(p["id"], key=p["key"], generation=n["generation"] - 1, fitness=None)
            g.add_edge(p["id"], n["id"])
            stack.append(p)
    rows: dict[int, list[int]] = {}
    for node, data in g.nodes(data=True):
        rows.setdefault(data["generation"], []).append(node)
    pos = {}
    for gen, nodes in rows.items():
        for i, node in enumerate(sorted(nodes, key=lambda n: g.nodes[n]["key"])):
            pos[node] = (i - (len(nodes) - 1) / 2, gen)
    fit = [g.nodes[n]["fitness"] if g.nodes[n]["fitness"] is not None else np.nan for n in g]
    width = max(len(v) for v in rows.values())
    fig = Figure(figsize=(max(5.0, 1.4 * width), 1.1 * len(rows) + 1.5))
    ax = fig.subplots()
    nx.draw_networkx_edges(g, pos, ax=ax, arrows=True, edge_color="0.55", arrowsize=12,
                           connectionstyle="arc3,rad=0.18", node_size=900)
    drawn = nx.draw_networkx_nodes(g, pos, ax=ax, node_color=fit, cmap="viridis",
                                   node_size=900, edgecolors="black")
    # dark text on a light box: readable on every colour of the map (white was not on yellow)
    nx.draw_networkx_labels(g, pos, {n: g.nodes[n]["key"] for n in g}, ax=ax, font_size=7,
                            font_color="black", bbox={"boxstyle": "round,pad=0.15",
                                                      "facecolor": "white", "alpha": 0.85,
                                                      "linewidth": 0})
    fig.colorbar(drawn, ax=ax, label="learned fitness", shrink=0.8)
    ax.set_yticks(sorted(rows))
    ax.set_ylabel("generation")
    ax.tick_params(left=True, labelleft=True)
    ax.set_title(f"ancestry of {tree['key']}")
    fig.tight_layout()
    return fig


def draw_lineage(tree: dict[str, Any], path: str | Path) -> Path:
    """The ancestry of ``tree`` as a picture file (written atomically)."""
    with atomic_path(path) as tmp:
        lineage_figure(tree).savefig(tmp, dpi=110)
    return Path(path)
