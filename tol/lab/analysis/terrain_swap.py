"""Champions across worlds: the best individuals' learned controllers replayed on other
terrains, so that a gait learned on flat ground can be set against rough ground, and the
reverse. Each replay keeps everything of the individual's own learning run (its trial
settings, task, target, the terrains' settings) but the terrain, and is stored."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
from sqlalchemy import select

from tol.body import build_body
from tol.core.errors import InputError
from tol.core.settings import to_dict
from tol.db.models import Individual, WorldReplay
from tol.db.rows import experiment_id
from tol.db.session import Database
from tol.genome.io import genome_from_dict
from tol.lab.analysis.queries import best
from tol.learn.config import check_sources, trial_sources
from tol.learn.store import stored_config
from tol.sim.terrains import check_terrain_name
from tol.trial.evaluate import Evaluator


def parse_worlds(text: str) -> list[str]:
    """``flat,hills,rough`` as terrain names, each checked (one line if unknown)."""
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise InputError("--worlds: name at least one terrain (flat,hills,rough)")
    for n in names:
        check_terrain_name(n)
    return list(dict.fromkeys(names))


def replay_on_worlds(db: Database, terrains: list[str], n: int,
                     experiment: int | None = None) -> list[dict[str, Any]]:
    """Replay the ``n`` best individuals on each terrain; store and return one row per
    individual: its key, stored fitness and the fitness on every terrain."""
    exp = experiment_id(db, experiment)
    champions = best(db, n, exp)
    planned = []
    for r in champions:  # every world checked before any is replayed or stored
        run = stored_config(r["run_config"])
        worlds = [replace(run.world, terrain=terrain, resample="never",
                          options=run.world.options if terrain == run.world.terrain else {})
                  for terrain in terrains]  # a terrain's options are its own
        for world in worlds:
            check_sources(r["sources"], trial_sources(run.learning.trial, world),
                          f"the replay of {r['key']} in {db.url}")
        planned.append((r, run, worlds))
    rows = []
    for r, run, worlds in planned:
        body = build_body(genome_from_dict(r["genome"]))
        weights = np.array(r["weights"], dtype=float)
        scores: dict[str, float] = {}
        with db.session() as s:
            for terrain, world in zip(terrains, worlds, strict=True):
                (result,) = Evaluator(body, run.learning.trial, world=world).evaluate(weights)
                scores[terrain] = result.value
                s.add(WorldReplay(experiment_id=exp, individual_id=r["id"], terrain=terrain,
                                  world=to_dict(world), fitness=result.value,
                                  failure=result.failure))
            s.commit()
        rows.append({"id": r["id"], "key": r["key"], "fitness": r["fitness"],
                     "learned_on": run.world.terrain, "worlds": scores})
    return rows


def format_worlds(rows: list[dict[str, Any]], terrains: list[str]) -> str:
    """The table ``tol db best --worlds`` prints: fitness per terrain, per individual."""
    head = f"{'individual':<12} {'learned on':<12} {'stored':>8}" + "".join(
        f" {t[:12]:>12}" for t in terrains)
    lines = [head]
    for r in rows:
        lines.append(f"{r['key']:<12} {r['learned_on'][:12]:<12} {r['fitness']:>8.3f}"
                     + "".join(f" {r['worlds'][t]:>12.3f}" for t in terrains))
    return "\n".join(lines)


def stored_replays(db: Database, experiment: int) -> dict[str, dict[str, float]]:
    """The latest replay of each individual on each terrain: key -> terrain -> fitness."""
    with db.session() as s:
        rows = s.execute(select(Individual.key, WorldReplay.terrain, WorldReplay.fitness)
                         .join(Individual, Individual.id == WorldReplay.individual_id)
                         .where(WorldReplay.experiment_id == experiment)
                         .order_by(WorldReplay.id)).all()
    out: dict[str, dict[str, float]] = {}
    for key, terrain, fitness in rows:
        out.setdefault(key, {})[terrain] = fitness
    return out
