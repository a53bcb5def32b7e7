"""Questions people ask of a lineage database, as plain functions (for commands and
notebooks): per-generation summaries, an individual's ancestry, the best individuals.
"""

from __future__ import annotations

from itertools import combinations
from typing import Any

import numpy as np
from sqlalchemy import func, select

from tol.db.models import Experiment, GenomeRecord, Individual, LearningRun, PopulationMember
from tol.db.session import Database
from tol.errors import InputError
from tol.genome.io import genome_from_dict
from tol.genome.lattice import lattice


def experiment_id(db: Database, experiment: int | None = None) -> int:
    """The given experiment, or the latest one."""
    with db.session() as s:
        if experiment is not None:
            if s.get(Experiment, experiment) is None:
                raise InputError(f"there is no experiment {experiment} in {db.url}")
            return experiment
        latest = s.scalar(select(func.max(Experiment.id)))
    if latest is None:
        raise InputError(f"{db.url} holds no evolution experiment")
    return latest


def descriptor(graph: dict[str, Any]) -> np.ndarray:
    """A body's shape in numbers: modules, hinges, bricks, limbs, width, length, height."""
    g = genome_from_dict(graph)
    cells = np.array([c.pos for c in lattice(g).values()])
    kinds = [d["type"] for _, d in g.nodes(data=True)]
    extent = cells.max(axis=0) - cells.min(axis=0) + 1
    return np.array([len(kinds), kinds.count("hinge"), kinds.count("brick"),
                     g.out_degree("core") if "core" in g else 0, *extent], dtype=float)


def diversity(graphs: list[dict[str, Any]]) -> float:
    """Mean pairwise L1 distance between body descriptors (0 when all bodies match)."""
    if len(graphs) < 2:
        return 0.0
    d = [descriptor(g) for g in graphs]
    return float(np.mean([np.abs(a - b).sum() for a, b in combinations(d, 2)]))


def summary(db: Database, experiment: int | None = None) -> dict[str, Any]:
    """Per generation: size, best, mean and median fitness, morphological diversity."""
    exp_id = experiment_id(db, experiment)
    with db.session() as s:
        exp = s.get(Experiment, exp_id)
        rows = s.execute(
            select(PopulationMember.generation, Individual.fitness, GenomeRecord.hash,
                   GenomeRecord.graph)
            .join(Individual, Individual.id == PopulationMember.individual_id)
            .join(GenomeRecord, GenomeRecord.id == Individual.genome_id)
            .where(PopulationMember.experiment_id == exp_id)
            .order_by(PopulationMember.generation)).all()
        born = dict(s.execute(select(Individual.born, func.count()).where(
            Individual.experiment_id == exp_id).group_by(Individual.born)).all())
        failed = s.scalar(select(func.count()).where(Individual.experiment_id == exp_id,
                                                     Individual.status == "failed"))
        info = {"experiment": exp_id, "name": exp.name, "seed": exp.seed, "status": exp.status,
                "generations_completed": exp.generation + 1, "failed_individuals": failed}
    gens: dict[int, list] = {}
    for gen, fit, digest, graph in rows:
        gens.setdefault(gen, []).append((fit, digest, graph))
    table = []
    for gen, members in sorted(gens.items()):
        f = np.array([m[0] for m in members], dtype=float)
        table.append({"generation": gen, "size": len(members), "born": born.get(gen, 0),
                      "best": float(f.max()), "mean": float(f.mean()),
                      "median": float(np.median(f)),
                      "distinct_bodies": len({m[1] for m in members}),
                      "diversity": diversity([m[2] for m in members])})
    return {**info, "generations": table}


def find_individual(db: Database, ref: str, experiment: int | None = None) -> Individual:
    """An individual by database id or by key ("g3-i2", in the latest experiment)."""
    with db.session() as s:
        if ref.isdigit():
            ind = s.get(Individual, int(ref))
        else:
            ind = s.scalars(select(Individual).where(
                Individual.key == ref,
                Individual.experiment_id == experiment_id(db, experiment))).first()
        if ind is None:
            raise InputError(f"there is no individual {ref!r} in {db.url}")
        return ind


def lineage(db: Database, ref: str, experiment: int | None = None) -> dict[str, Any]:
    """The individual and its ancestors back to generation 0, as a nested tree."""
    root = find_individual(db, ref, experiment)
    seen: set[int] = set()
    with db.session() as s:
        def node(ind_id: int) -> dict[str, Any]:
            ind = s.get(Individual, ind_id)
            parents = [p for p in (ind.parent1_id, ind.parent2_id) if p is not None]
            out = {"id": ind.id, "key": ind.key, "generation": ind.born, "origin": ind.origin,
                   "fitness": ind.fitness, "modules": ind.modules, "hinges": ind.hinges,
                   "inherited_weights": ind.inherited, "parents": []}
            if ind.id in seen:  # an ancestor met twice: shown once in full
                out["repeated"] = True
                return out
            seen.add(ind.id)
            out["parents"] = [node(p) for p in parents]
            return out
        return node(root.id)


def render_tree(tree: dict[str, Any]) -> str:
    """A lineage as a terminal tree."""
    lines: list[str] = []

    def label(n: dict[str, Any]) -> str:
        fit = "failed" if n["fitness"] is None else f"fitness {n['fitness']:.3f}"
        more = ", see above" if n.get("repeated") else ""
        return (f"{n['key']} (id {n['id']}, generation {n['generation']}, {fit}, "
                f"{n['modules']} modules, {n['origin']}{more})")

    def walk(n: dict[str, Any], prefix: str, last: bool, top: bool) -> None:
        lines.append(label(n) if top else f"{prefix}{'└── ' if last else '├── '}{label(n)}")
        kids = n["parents"]
        for i, k in enumerate(kids):
            walk(k, prefix if top else prefix + ("    " if last else "│   "),
                 i == len(kids) - 1, False)

    walk(tree, "", True, True)
    return "\n".join(lines)


def best(db: Database, n: int = 5, experiment: int | None = None) -> list[dict[str, Any]]:
    """The best individuals of an experiment, with what is needed to replay them."""
    exp_id = experiment_id(db, experiment)
    with db.session() as s:
        rows = s.scalars(select(Individual).where(
            Individual.experiment_id == exp_id, Individual.fitness.is_not(None))
            .order_by(Individual.fitness.desc(), Individual.id).limit(n)).all()
        out = []
        for ind in rows:
            run = s.scalars(select(LearningRun).where(LearningRun.individual_id == ind.id)).first()
            out.append({"id": ind.id, "key": ind.key, "generation": ind.born,
                        "fitness": ind.fitness, "modules": ind.modules, "hinges": ind.hinges,
                        "origin": ind.origin, "weights": ind.weights,
                        "genome": ind.genome.graph, "learning_run": run.id if run else None,
                        "duration": (run.config["trial"]["duration"] if run else None),
                        "target_angle": (run.config["trial"]["gamma_deg"] if run else None)})
    return out


def draw_lineage(tree: dict[str, Any], path: str) -> str:
    """A picture of an ancestry: one row per generation (newest at the top), nodes
    coloured by learned fitness, edges from parent to child."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import networkx as nx

    from tol.files import atomic_path

    g = nx.DiGraph()

    def add(n: dict[str, Any]) -> None:
        g.add_node(n["id"], key=n["key"], generation=n["generation"], fitness=n["fitness"])
        for p in n["parents"]:
            add(p)
            g.add_edge(p["id"], n["id"])

    add(tree)
    rows: dict[int, list[int]] = {}
    for node, data in g.nodes(data=True):
        rows.setdefault(data["generation"], []).append(node)
    pos = {}
    for gen, nodes in rows.items():
        for i, node in enumerate(sorted(nodes, key=lambda n: g.nodes[n]["key"])):
            pos[node] = (i - (len(nodes) - 1) / 2, gen)
    fit = [g.nodes[n]["fitness"] if g.nodes[n]["fitness"] is not None else np.nan for n in g]
    width = max(len(v) for v in rows.values())
    fig, ax = plt.subplots(figsize=(max(5.0, 1.4 * width), 1.1 * len(rows) + 1.5))
    nx.draw_networkx_edges(g, pos, ax=ax, arrows=True, edge_color="0.55", arrowsize=12,
                           connectionstyle="arc3,rad=0.18", node_size=900)
    drawn = nx.draw_networkx_nodes(g, pos, ax=ax, node_color=fit, cmap="viridis",
                                   node_size=900, edgecolors="black")
    nx.draw_networkx_labels(g, pos, {n: g.nodes[n]["key"] for n in g}, ax=ax, font_size=7,
                            font_color="white")
    fig.colorbar(drawn, ax=ax, label="learned fitness", shrink=0.8)
    ax.set_yticks(sorted(rows))
    ax.set_ylabel("generation")
    ax.tick_params(left=True, labelleft=True)
    ax.set_title(f"ancestry of {tree['key']}")
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
    return path
