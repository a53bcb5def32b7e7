"""Worlds that differ and change: schedules, resampled terrain, champions across worlds."""

from __future__ import annotations

import json
import sqlite3
import uuid
from pathlib import Path

import numpy as np
import pytest

from tests.cli import assert_refused, one_generation, tiny_experiment, tol
from tol.trial.config import WorldConfig

CHANGING = one_generation("changing", 3).replace("generations = 1", "generations = 2") + """
[world]
terrain = "flat"
terrain_seed = 4

[[world.changes]]
generation = 1
terrain = "rough"

[[world.changes]]
generation = 2
rough.height = 0.04
"""


def rows(db: Path, sql: str) -> list[tuple]:
    with sqlite3.connect(db) as con:
        return con.execute(sql).fetchall()


def test_a_world_changes_on_its_schedule_and_the_keys_not_named_stay():
    w = WorldConfig(terrain_seed=4, changes=(
        {"generation": 1, "terrain": "rough"}, {"generation": 2, "rough": {"height": 0.04}}))
    assert (w.at(0).terrain, w.at(1).terrain, w.at(2).terrain) == ("flat", "rough", "rough")
    assert w.at(1).rough.height == 0.02 and w.at(2).rough.height == 0.04
    assert w.at(2).terrain_seed == 4 and w.at(2).changes == ()


@pytest.mark.slow
def test_each_generation_learns_in_its_world_and_the_database_says_so(tmp_path):
    (tmp_path / "c.toml").write_text(CHANGING)
    run = tol("evolve", "c.toml", "--db", "c.db", "--quiet", cwd=tmp_path)
    assert run.code == 0, run.err
    worlds = {born: json.loads(w)["terrain"] for born, w in
              rows(tmp_path / "c.db", "SELECT born, world FROM individuals")}
    assert worlds == {0: "flat", 1: "rough", 2: "rough"}
    heights = {json.loads(w)["rough"]["height"] for (w,) in
               rows(tmp_path / "c.db", "SELECT world FROM individuals WHERE born = 2")}
    assert heights == {0.04}
    summary = tol("db", "summary", "c.db", "--json", cwd=tmp_path).json()
    assert [g["world"]["terrain"] for g in summary["generations"]] == ["flat", "rough", "rough"]
    text = tol("db", "summary", "c.db", cwd=tmp_path).out
    assert "rough (directed)" in text and "survivors were re-scored" in text
    seeds = {s for (s,) in rows(tmp_path / "c.db", "SELECT world_seed FROM trials")}
    assert seeds == {None, 4}  # flat trials have no terrain; the rough ones its seed


@pytest.mark.slow
def test_a_resume_across_a_change_is_exact(tmp_path):
    from tol.db.session import open_database
    from tol.evolution import evolve, load_experiment
    from tol.evolution.infancy import learn_newborn
    from tol.execution import make_executor

    (tmp_path / "c.toml").write_text(CHANGING)
    exp = load_experiment(tmp_path / "c.toml")
    whole, part = (open_database(str(tmp_path / n)) for n in ("whole.db", "part.db"))
    evolve(exp, whole, make_executor(exp.execution), log=lambda m: None)
    calls = []

    def stopped_in_generation_1(job):  # Ctrl-C while the fifth newborn (generation 1) learns
        calls.append(job.key)
        if len(calls) == 5:
            raise KeyboardInterrupt
        return learn_newborn(job)

    with pytest.raises(KeyboardInterrupt):
        evolve(exp, part, make_executor(exp.execution), log=lambda m: None,
               learner=stopped_in_generation_1)
    evolve(exp, part, make_executor(exp.execution), resume=True, log=lambda m: None)
    same = "SELECT key, fitness, world FROM individuals ORDER BY key"
    assert rows(tmp_path / "part.db", same) == rows(tmp_path / "whole.db", same)
    assert len(rows(tmp_path / "part.db", same)) == 9


@pytest.mark.parametrize(("change", "needle"), [
    ("generation = 3\nterrain = 'hills'", "world.changes[0].generation: 3 is past the last"),
    ("generation = 1\nterrain = 'hills'\n[[world.changes]]\ngeneration = 1\nterrain = 'rough'",
     "world.changes[1].generation: two changes at generation 1"),
    ("generation = 1\nterrian = 'hills'", "world.changes[0].terrian: unknown key"),
    ("generation = 1\nterrain = 'moon'", "world.changes[0].terrain: unknown terrain 'moon'"),
    ("generation = 1\nhills.height = -1.0", "world.changes[0].hills.height: must be positive"),
    ("terrain = 'hills'", "world.changes[0].generation: must be a generation from 1 on"),
])
def test_a_bad_schedule_is_refused_before_anything_is_written(tmp_path, change, needle):
    (tmp_path / "b.toml").write_text(one_generation("b", 1).replace(
        "generations = 1", "generations = 2") + f"\n[[world.changes]]\n{change}\n")
    assert_refused(tol("evolve", "b.toml", "--db", "b.db", cwd=tmp_path), needle)
    assert not (tmp_path / "b.db").exists()


@pytest.mark.slow
def test_terrain_seeds_are_drawn_per_newborn_and_per_trial_reproducibly(tmp_path):
    for mode in ("newborn", "trial"):
        text = one_generation(mode, 2) + f'\n[world]\nterrain = "rough"\nresample = "{mode}"\n'
        (tmp_path / f"{mode}.toml").write_text(text)
        for db in ("a.db", "b.db"):
            run = tol("evolve", f"{mode}.toml", "--db", f"{mode}-{db}", "--quiet",
                           cwd=tmp_path)
            assert run.code == 0, run.err
        trials = "SELECT r.individual_id, t.world_seed, t.fitness FROM trials t JOIN " \
                 "learning_runs r ON r.id = t.run_id ORDER BY t.id"
        a = rows(tmp_path / f"{mode}-a.db", trials)
        assert a == rows(tmp_path / f"{mode}-b.db", trials)  # the seeds come from the seed
        per_newborn: dict[int, set[int]] = {}
        for ind, seed, _ in a:
            per_newborn.setdefault(ind, set()).add(seed)
        if mode == "newborn":  # one terrain per newborn, a different one for each
            assert all(len(s) == 1 for s in per_newborn.values())
            assert len(set.union(*per_newborn.values())) == len(per_newborn)
        else:  # a new terrain for every trial
            assert len({seed for _, seed, _ in a}) == len(a)


@pytest.mark.slow
def test_champions_are_replayed_on_every_named_world_and_stored(tmp_path):
    (tmp_path / "e.toml").write_text(one_generation("e", 1))
    assert tol("evolve", "e.toml", "--db", "e.db", "--quiet", cwd=tmp_path).code == 0
    run = tol("db", "best", "e.db", "-n", "2", "--worlds", "flat,hills,rough", "--export",
                   "best", "--json", cwd=tmp_path)
    assert run.code == 0, run.err
    for r in run.json():
        assert set(r["worlds"]) == {"flat", "hills", "rough"}
        assert r["worlds"]["flat"] == pytest.approx(r["fitness"], abs=1e-12)  # as it learned
    stored = rows(tmp_path / "e.db", "SELECT terrain, fitness FROM world_replays")
    assert len(stored) == 6
    text = tol("db", "best", "e.db", "-n", "1", "--worlds", "hills", "--export", "b2",
                    cwd=tmp_path).out
    assert text.splitlines()[0].split() == ["individual", "learned", "on", "stored", "hills"]
    assert_refused(tol("db", "best", "e.db", "--worlds", "moon", cwd=tmp_path),
                   "unknown terrain 'moon'")


@pytest.mark.slow
@pytest.mark.parametrize("mode", ["rescore", "keep"])
def test_survivors_are_scored_in_the_world_they_live_in(tmp_path, mode):
    from tol.body import build_body
    from tol.evolution.experiment import load_experiment
    from tol.genome.io import genome_from_dict
    from tol.trial.evaluate import Evaluator

    file = tmp_path / "c.toml"
    file.write_text(CHANGING.replace("[population]", f"[selection]\nworld_change = '{mode}'\n"
                                     "[population]"))
    run = tol("evolve", file, "--db", "c.db", "--quiet", cwd=tmp_path)
    assert run.code == 0, run.err
    members = rows(tmp_path / "c.db", "SELECT p.generation, p.fitness, i.fitness, i.born, "
                   "i.weights, g.graph, r.seed FROM population p JOIN individuals i ON "
                   "i.id = p.individual_id JOIN genomes g ON g.id = i.genome_id JOIN "
                   "learning_runs r ON r.individual_id = i.id")
    older = [m for m in members if m[3] < m[0] and m[0] >= 1 and m[3] < 1]  # flat-born, later
    assert older, "no parent survived the change: the test shows nothing"
    if mode == "keep":
        assert all(m[1] is None for m in members)
        return
    exp = load_experiment(file)
    for gen, now, learned, _, weights, graph, seed in older:
        world = exp.world.at(gen).for_run(seed)
        (replay,) = Evaluator(build_body(genome_from_dict(json.loads(graph))),
                              exp.learning.trial, world=world).evaluate(
            np.array(json.loads(weights)))
        assert now == replay.value != learned  # its score on rough ground, not on flat
    summary = tol("db", "summary", "c.db", "--json", cwd=tmp_path).json()
    best = {g["generation"]: g["best"] for g in summary["generations"]}
    for gen in (1, 2):
        assert best[gen] == max(m[1] if m[1] is not None else m[2]
                                for m in members if m[0] == gen)


def test_a_scheduled_terrain_that_cannot_be_built_is_refused_before_generation_0(tmp_path):
    """A builder named only in [[world.changes]] is built once before anything is stored,
    not first at the generation that needs it (when every newborn would fail)."""
    name = f"moon_{uuid.uuid4().hex[:8]}"
    (tmp_path / f"{name}.py").write_text("def moon(spec, seed):\n    raise ValueError('no')\n")
    file = tmp_path / "later.toml"
    file.write_text(tiny_experiment("later", 3, generations=2, extra=(
        f'[[world.changes]]\ngeneration = 1\nterrain = "{name}:moon"\n')))
    run = tol("evolve", file, "--db", "later.db", "--quiet", cwd=tmp_path)
    assert_refused(run, f"terrain {name}:moon, building the world, failed (ValueError: no)")
    assert not (tmp_path / "later.db").exists()


@pytest.mark.parametrize(("setting", "needle"), [
    ("world.resample=newborn", "world.resample: 'newborn' draws a terrain per newborn"),
    ("world.changes=[{generation=1, terrain='hills'}]", "world.changes: a learning run has one"),
])
def test_what_only_evolution_can_use_is_refused_by_a_single_run(tmp_path, setting, needle):
    for command in (["learn", "gecko7", "--db", "s.db", "--budget", "3"],
                    ["simulate", "gecko7"]):
        assert_refused(tol(*command, "--set", setting, cwd=tmp_path), needle)
    assert not (tmp_path / "s.db").exists()
