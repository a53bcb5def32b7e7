"""Questions people ask of a lineage database, as plain functions (for commands and
notebooks): per-generation summaries, an individual's ancestry, the best individuals,
what learning added, the fitness distributions and body traits per generation.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from sqlalchemy import func, select

from tol.body.morphology import diversity, size
from tol.core.errors import InputError
from tol.core.settings import ConfigError, from_dict, to_dict
from tol.core.streams import can_show
from tol.db.models import (
    Experiment,
    GenomeRecord,
    Individual,
    LearningRun,
    PopulationMember,
    Status,
    TrialRecord,
)
from tol.db.rows import experiment_id, find_individual, stored_id
from tol.db.session import Database
from tol.lab.analysis import BEST_N
from tol.sim.terrains import TERRAINS
from tol.trial.config import WorldConfig
from tol.trial.result import FAILED_FITNESS


def summary(db: Database, experiment: int | None = None) -> dict[str, Any]:
    """Per generation: size, best, mean and median fitness, morphological diversity. An
    asynchronous run's "generations" are its blocks of ``offspring`` births, the population
    recorded after each."""
    exp_id = experiment_id(db, experiment)
    with db.session() as s:
        exp = s.get(Experiment, exp_id)
        rows = s.execute(
            select(PopulationMember.generation,  # re-scored in its generation's world, or learned
                   func.coalesce(PopulationMember.fitness, Individual.fitness),
                   GenomeRecord.hash, GenomeRecord.graph, PopulationMember.cell)
            .join(Individual, Individual.id == PopulationMember.individual_id)
            .join(GenomeRecord, GenomeRecord.id == Individual.genome_id)
            .where(PopulationMember.experiment_id == exp_id)
            .order_by(PopulationMember.generation)).all()
        born = dict(s.execute(select(Individual.born, func.count()).where(
            Individual.experiment_id == exp_id).group_by(Individual.born)).all())
        failed = s.scalar(select(func.count()).where(Individual.experiment_id == exp_id,
                                                     Individual.status == Status.FAILED))
        selection = exp.config.get("selection") or {}
        mode = selection.get("mode", "generational")
        rescored = s.scalar(select(func.count()).where(PopulationMember.experiment_id == exp_id,
                                                       PopulationMember.fitness.is_not(None)))
        world = stored_world(exp.config)
        info = {"experiment": exp_id, "name": exp.name, "seed": exp.seed, "status": exp.status,
                "mode": mode, "generations_completed": exp.generation + 1,
                "world_change": selection.get("world_change", "keep"), "rescored": rescored,
                "failed_individuals": failed}
    gens: dict[int, list] = {}
    for gen, fit, digest, graph, cell in rows:
        gens.setdefault(gen, []).append((fit, digest, graph, cell))
    # a MAP-Elites experiment stores its archive's grid with it (no older one has a grid)
    cells = int(np.prod(selection["archive"]["bins"])) if mode == "map_elites" else None
    table = []
    for gen, members in sorted(gens.items()):
        f = np.array([m[0] for m in members], dtype=float)
        row = {"generation": gen, "size": len(members), "born": born.get(gen, 0),
               "best": float(f.max()), "mean": float(f.mean()),
               "median": float(np.median(f)),
               "distinct_bodies": len({m[1] for m in members}),
               "diversity": diversity([m[2] for m in members]),
               "world": world_of_generation(world, gen)}
        if cells is not None:  # the archive: its elites' share of the cells, its QD-score
            row |= {"coverage": len(members) / cells,
                    "qd_score": float((f - FAILED_FITNESS).sum())}
        table.append(row)
    return {**info, "generations": table}


def archive_grid(db: Database, experiment: int | None = None
                 ) -> tuple[dict[str, Any], np.ndarray] | None:
    """A MAP-Elites experiment's last archive: its grid (``[selection.archive]`` as
    stored) and the elites' fitness per cell, shaped by the bins (NaN: an empty cell);
    None for an experiment of another mode."""
    exp_id = experiment_id(db, experiment)
    with db.session() as s:
        exp = s.get(Experiment, exp_id)
        selection = exp.config.get("selection") or {}
        if selection.get("mode") != "map_elites":
            return None
        rows = s.execute(select(PopulationMember.cell, func.coalesce(
            PopulationMember.fitness, Individual.fitness))
            .join(Individual, Individual.id == PopulationMember.individual_id)
            .where(PopulationMember.experiment_id == exp_id,
                   PopulationMember.generation == exp.generation)).all()
    grid = selection["archive"]
    fitness = np.full(int(np.prod(grid["bins"])), np.nan)
    for cell, f in rows:
        fitness[cell] = f
    return grid, fitness.reshape(grid["bins"])


def stored_world(config: dict[str, Any]) -> WorldConfig | None:
    """An experiment's ``[world]`` as today's tree reads it (None if it no longer reads)."""
    try:
        return from_dict(WorldConfig, config.get("world") or {})
    except ConfigError:
        return None


def world_of_generation(world: WorldConfig | None, generation: int) -> dict[str, Any]:
    """The world a generation's newborns learned in: task, terrain and the terrain's
    settings and seed (with ``resample``, each newborn's or trial's seed is its own)."""
    if world is None:
        return {}
    w = world.at(generation)
    out: dict[str, Any] = {"task": w.task, "terrain": w.terrain}
    if w.terrain in TERRAINS.tables():
        out[w.terrain] = to_dict(getattr(w, w.terrain))
    if w.terrain != TERRAINS.default:
        out.update(terrain_seed=w.terrain_seed, resample=w.resample)
    if w.options:
        out["options"] = w.options
    return out


def lineage(db: Database, ref: str, experiment: int | None = None) -> dict[str, Any]:
    """The individual and its ancestors back to generation 0, as a nested tree.

    Built without recursion, so that any depth of ancestry works; an ancestor met twice is
    shown once in full (``repeated`` the other times), and a parent that is not in the
    database (deleted by hand, say) is a leaf marked ``missing``.
    """
    root = find_individual(db, ref, experiment)
    seen: set[int] = set()
    with db.session() as s:
        def entry(ind_id: int) -> tuple[dict[str, Any], list[int]]:
            ind = s.get(Individual, ind_id)
            if ind is None:
                return {"id": ind_id, "key": f"#{ind_id}", "generation": None,
                        "origin": None, "fitness": None, "modules": None, "hinges": None,
                        "inherited_weights": None, "parents": [], "missing": True}, []
            out = {"id": ind.id, "key": ind.key, "generation": ind.born, "origin": ind.origin,
                   "fitness": ind.fitness, "modules": ind.modules, "hinges": ind.hinges,
                   "inherited_weights": ind.inherited, "parents": []}
            if ind.id in seen:
                out["repeated"] = True
                return out, []
            seen.add(ind.id)
            return out, [p for p in (ind.parent1_id, ind.parent2_id) if p is not None]

        tree, parents = entry(root.id)
        stack = [(tree, pid) for pid in reversed(parents)]  # depth first, first parent first
        while stack:
            node, pid = stack.pop()
            child, more = entry(pid)
            node["parents"].append(child)
            stack += [(child, p) for p in reversed(more)]
        return tree


BRANCHES = {True: ("├── ", "└── ", "│   "), False: ("|-- ", "`-- ", "|   ")}  # Unicode, ASCII


def render_tree(tree: dict[str, Any], unicode: bool | None = None) -> str:
    """A lineage as a terminal tree (iterative, like :func:`lineage`), drawn with box
    characters where stdout can show them (``unicode`` None), else in ASCII."""
    if unicode is None:
        unicode = can_show("".join(BRANCHES[True]))
    middle, end, through = BRANCHES[unicode]

    def label(n: dict[str, Any]) -> str:
        if n.get("missing"):
            return f"individual id {n['id']} (not in the database)"
        fit = "failed" if n["fitness"] is None else f"fitness {n['fitness']:.3f}"
        more = ", see above" if n.get("repeated") else ""
        return (f"{n['key']} (id {n['id']}, generation {n['generation']}, {fit}, "
                f"{n['modules']} modules, {n['origin']}{more})")

    lines = [label(tree)]
    stack = [(k, "", i == len(tree["parents"]) - 1) for i, k in
             reversed(list(enumerate(tree["parents"])))]
    while stack:
        n, prefix, last = stack.pop()
        lines.append(f"{prefix}{end if last else middle}{label(n)}")
        inner = prefix + ("    " if last else through)
        kids = n["parents"]
        stack += [(k, inner, i == len(kids) - 1) for i, k in reversed(list(enumerate(kids)))]
    return "\n".join(lines)




def best(db: Database, n: int = BEST_N, experiment: int | None = None,
         distinct: bool = False) -> list[dict[str, Any]]:
    """The best individuals of an experiment, with what is needed to replay them; with
    ``distinct`` the best of each body only, with ``clones``: how many other individuals
    that learned have that very genome."""
    if not stored_id(n) or n < 1:
        raise InputError(f"the number of individuals must be from 1 to 2**63 - 1, got {n!r}")
    exp_id = experiment_id(db, experiment)
    learned = (Individual.experiment_id == exp_id, Individual.fitness.is_not(None))
    order = (Individual.fitness.desc(), Individual.id)
    with db.session() as s:
        if distinct:
            copies = dict(s.execute(select(Individual.genome_id, func.count())
                                    .where(*learned).group_by(Individual.genome_id)).all())
            firsts: dict[int, int] = {}
            for ind_id, genome_id in s.execute(select(Individual.id, Individual.genome_id)
                                               .where(*learned).order_by(*order)):
                firsts.setdefault(genome_id, ind_id)
                if len(firsts) == n:
                    break
            rows = [s.get(Individual, i) for i in firsts.values()]
        else:
            rows = s.scalars(select(Individual).where(*learned).order_by(*order)
                             .limit(n)).all()
        out = []
        for ind in rows:
            run = s.scalars(select(LearningRun).where(LearningRun.individual_id == ind.id)).first()
            out.append({"id": ind.id, "key": ind.key, "generation": ind.born,
                        "fitness": ind.fitness, "modules": ind.modules, "hinges": ind.hinges,
                        "origin": ind.origin, "weights": ind.weights,
                        "genome": ind.genome.graph, "learning_run": run.id if run else None,
                        "run_config": run.config if run else None,
                        "sources": run.sources if run else None,
                        "versions": run.versions if run else None})
            if distinct:
                out[-1]["clones"] = copies[ind.genome_id] - 1
    return out


def learning_delta(db: Database, experiment: int) -> dict[int, float]:
    """Per generation of birth: the mean of (learned fitness - the fitness of the first
    trial), the first trial being the inherited controller (or, without inheritance, the
    learner's first sample): what infancy added to what the newborn was born with."""
    with db.session() as s:
        rows = s.execute(
            select(Individual.born, Individual.fitness, TrialRecord.fitness)
            .join(LearningRun, LearningRun.individual_id == Individual.id)
            .join(TrialRecord, (TrialRecord.run_id == LearningRun.id)
                  & (TrialRecord.index == 0))
            .where(Individual.experiment_id == experiment,
                   Individual.fitness.is_not(None))).all()
    per: dict[int, list[float]] = {}
    for born, learned, first in rows:
        if first is not None:  # a failed first trial has no fitness to gain from
            per.setdefault(born, []).append(learned - first)
    return {g: float(np.mean(v)) for g, v in sorted(per.items())}


def fitness_by_generation(db: Database, experiment: int) -> dict[int, list[float]]:
    """Per generation: the fitness of every member alive in it, in that generation's
    world (a re-scored survivor's re-scored fitness), for distributions."""
    with db.session() as s:
        rows = s.execute(
            select(PopulationMember.generation, PopulationMember.fitness, Individual.fitness)
            .join(Individual, Individual.id == PopulationMember.individual_id)
            .where(PopulationMember.experiment_id == experiment)
            .order_by(PopulationMember.generation, Individual.id)).all()
    out: dict[int, list[float]] = {}
    for generation, rescored, learned in rows:
        value = learned if rescored is None else rescored
        if value is not None:
            out.setdefault(generation, []).append(float(value))
    return out


COUNTS = ("modules", "hinges", "bricks", "limbs")  # stored with every individual


SIZES = ("extent", "height")  # metres, from the body at rest


TRAITS = (*COUNTS, *SIZES)


def body_traits(db: Database, experiment: int) -> dict[int, dict[str, float]]:
    """Per generation: the population's mean of each body trait."""
    return {g: dict(zip(TRAITS, v.mean(axis=0).tolist(), strict=True))
            for g, v in _members_traits(db, experiment).items()}


def trait_bands(db: Database, experiment: int) -> dict[int, dict[str, tuple[float, float]]]:
    """Per generation: the lower and upper quartile of each body trait over the members
    alive, the band a population's mean moves in."""
    return {g: {t: (float(lo), float(hi)) for t, lo, hi in
                zip(TRAITS, *np.percentile(v, [25, 75], axis=0), strict=True)}
            for g, v in _members_traits(db, experiment).items()}


def _members_traits(db: Database, experiment: int) -> dict[int, np.ndarray]:
    """Per generation: one row of TRAITS per member alive."""
    columns = [getattr(Individual, t) for t in COUNTS]
    with db.session() as s:
        rows = s.execute(select(PopulationMember.generation, GenomeRecord.hash,
                                GenomeRecord.graph, *columns)
                         .join(Individual, Individual.id == PopulationMember.individual_id)
                         .join(GenomeRecord, GenomeRecord.id == Individual.genome_id)
                         .where(PopulationMember.experiment_id == experiment)).all()
    sizes: dict[str, dict[str, float]] = {}
    per: dict[int, list] = {}
    for gen, digest, graph, *counts in rows:
        if digest not in sizes:
            sizes[digest] = size(graph)
        per.setdefault(gen, []).append([*counts, *(sizes[digest][k] for k in SIZES)])
    return {g: np.array(v, dtype=float) for g, v in sorted(per.items())}
