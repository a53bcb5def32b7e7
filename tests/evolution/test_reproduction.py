"""Crossover, mutation and weight inheritance."""

from __future__ import annotations

from collections import Counter

import networkx as nx
import numpy as np
import pytest

from tol.body import build_body
from tol.brain.brains import resolve_brain
from tol.brain.cpg import CPGNetwork
from tol.evolution.config import OPERATORS, MutationConfig, ReproductionConfig
from tol.evolution.inheritance import brain_map, inherit
from tol.evolution.reproduction import canonical, crossover, make_child, mutate
from tol.genome import GenomeError, validate

CPG_BRAIN = resolve_brain("cpg")


def test_crossover_takes_subtrees_from_both_parents(seed_genomes):
    a, b = seed_genomes["gecko7"], seed_genomes["spider9"]
    rng = np.random.default_rng(0)
    for _ in range(30):
        child = crossover(a, b, rng)
        from_a = {n for n in child if n.startswith("a.")}
        from_b = {n for n in child if n.startswith("b.")}
        assert "a.Core" in from_a and from_b  # A's core, a limb of B
        validate(child, max_modules=60)
        assert nx.is_arborescence(child)


def test_crossover_can_make_a_babyA_like_child(seed_genomes):
    """Most of a gecko with one leg of a spider: some child keeps 11+ gecko modules and
    gains a spider leg of 4 modules."""
    a, b = seed_genomes["gecko7"], seed_genomes["spider9"]
    rng = np.random.default_rng(1)
    found = False
    for _ in range(200):
        c = crossover(a, b, rng)
        n_a = sum(n.startswith("a.") for n in c)
        n_b = sum(n.startswith("b.") for n in c)
        found |= n_a >= 11 and n_b == 4
    assert found


def test_children_are_always_buildable_and_within_size(seed_genomes):
    rng = np.random.default_rng(2)
    rates = ReproductionConfig(max_modules=20)
    names = list(seed_genomes)
    for i in range(40):
        a = seed_genomes[names[i % 3]]
        b = seed_genomes[names[(i + 1) % 3]]
        birth = make_child(a, b, rng, rates, name=f"c{i}")
        assert birth.genome.number_of_nodes() <= 20
        build_body(birth.genome)  # validates and builds
        assert set(birth.genome) == {"core"} | {f"m{k}" for k in range(1, len(birth.genome))}


def test_failed_attempts_are_counted_by_reason(seed_genomes):
    rates = ReproductionConfig(crossover=0.0, max_modules=17, attempts=5,
                               mutation=MutationConfig(add=1.0, remove=0.0, orientation=0.0,
                                                       swap=0.0))
    with pytest.raises(GenomeError, match="too many modules: 5"):
        make_child(seed_genomes["spider9"], None, np.random.default_rng(0), rates)


def test_mutation_rates_are_respected(seed_genomes):
    rates = MutationConfig(add=0.3, remove=0.1, orientation=0.5, swap=0.2)
    rng = np.random.default_rng(3)
    counts = Counter()
    n = 3000
    for _ in range(n):
        _, ops = mutate(seed_genomes["spider9"], rng, rates)
        counts.update(ops)
    for op in OPERATORS:
        assert counts[op] / n == pytest.approx(getattr(rates, op), abs=0.03)


def test_each_mutation_does_what_it_says(seed_genomes):
    g = seed_genomes["gecko7"]
    only = {op: MutationConfig(**{o: float(o == op) for o in OPERATORS}) for op in OPERATORS}
    rng = np.random.default_rng(4)
    added, ops = mutate(g, rng, only["add"])
    assert ops == ["add"] and added.number_of_nodes() in (14, 15)
    removed, _ = mutate(g, rng, only["remove"])
    assert removed.number_of_nodes() < 13
    turned, _ = mutate(g, rng, only["orientation"])
    changed = [n for n in g if g.nodes[n]["orientation"] != turned.nodes[n]["orientation"]]
    assert len(changed) == 1 and g.nodes[changed[0]]["type"] == "hinge"
    swapped, _ = mutate(g, rng, only["swap"])
    kinds = [n for n in g if g.nodes[n]["type"] != swapped.nodes[n]["type"]]
    assert len(kinds) == 1


def test_canonical_names_do_not_change_the_body(seed_genomes):
    g = seed_genomes["babyA"]
    c = canonical(g, "baby")
    assert sorted(j.grid for j in build_body(c).joints) == sorted(
        j.grid for j in build_body(g).joints)


def test_a_clone_inherits_every_weight_in_place(seed_genomes):
    g = seed_genomes["spider9"]
    w = np.random.default_rng(5).random(18)
    clone = canonical(g, "clone")  # other node names, same body
    got, n = inherit(clone, [(g, w)], np.random.default_rng(0), CPG_BRAIN)
    assert n == 18
    assert brain_map(build_body(clone), got, CPG_BRAIN) == brain_map(build_body(g), w, CPG_BRAIN)


def test_inheritance_matches_joints_by_place(seed_genomes):
    gecko, baby = seed_genomes["gecko7"], seed_genomes["babyA"]
    w = np.random.default_rng(6).random(13)
    got, n = inherit(baby, [(gecko, w)], np.random.default_rng(0), CPG_BRAIN)
    assert n == 13  # babyA has all of gecko7's joints and couplings, plus 3 of its own
    mine = brain_map(build_body(baby), got, CPG_BRAIN)
    theirs = brain_map(build_body(gecko), w, CPG_BRAIN)
    for key, value in theirs.items():
        assert mine[key] == value
    assert len(got) == CPGNetwork.from_body(build_body(baby)).n_params


def test_second_parent_fills_what_the_first_lacks(seed_genomes):
    gecko, spider, baby = (seed_genomes[k] for k in ("gecko7", "spider9", "babyA"))
    wg, ws = np.zeros(13), np.ones(18)
    got, n = inherit(spider, [(gecko, wg), (spider, ws)], np.random.default_rng(0), CPG_BRAIN)
    assert n == 18
    bm = brain_map(build_body(spider), got, CPG_BRAIN)
    assert bm[("osc", (1, 0, 0))] == 0.0  # both have it: the first parent wins
    assert bm[("osc", (3, 0, 0))] == 1.0  # only the spider has it
    _, none = inherit(baby, [(gecko, None)], np.random.default_rng(0), CPG_BRAIN)
    assert none == 0


@pytest.mark.slow
def test_children_do_not_depend_on_string_hashing():
    """Worker processes hash strings differently; children must not follow set order."""
    import os
    import subprocess
    import sys

    code = ("import numpy as np, json;"
            "from tol.genome.io import find_genome, load_genome, genome_to_dict;"
            "from tol.evolution.reproduction import make_child, ReproductionConfig;"
            "a = load_genome('gecko7'); b = load_genome('spider9');"
            "rng = np.random.default_rng(0);"
            "print(json.dumps([genome_to_dict(make_child(a, b, rng, ReproductionConfig()).genome)"
            " for _ in range(20)]))")
    from tests.cli import ROOT

    outs = {subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                           text=True, env=dict(os.environ, PYTHONHASHSEED=str(h))).stdout
            for h in (1, 2, 3)}
    assert len(outs) == 1 and outs.pop().startswith("[")


def test_growth_settings_decide_what_new_modules_are(tmp_path):
    """reproduction.growth: the kinds' shares in random genomes and added modules, and the
    add mutation's chance of a limb, are settings of the tree."""
    from tests.cli import assert_refused, one_generation, tol
    from tol.evolution.config import GrowthConfig, MutationConfig
    from tol.evolution.reproduction import mutate
    from tol.genome.graph import module_stats, new_genome

    text = one_generation("g", 3).replace('initial = ["gecko7"]', "initial = []") \
        .replace("[learning]", "[reproduction.growth.kinds]\nhinge = 0\n[learning]")
    (tmp_path / "g.toml").write_text(text)
    assert tol("evolve", "g.toml", "--db", "g.db", "--generations", "0", "--quiet",
               cwd=tmp_path).code == 0
    import sqlite3

    with sqlite3.connect(tmp_path / "g.db") as con:
        assert {h for (h,) in con.execute("SELECT hinges FROM individuals")} == {0}
    rng = np.random.default_rng(0)
    g = new_genome()
    only_add = MutationConfig(add=1.0, remove=0.0, orientation=0.0, swap=0.0)
    grown = [mutate(g, rng, only_add, GrowthConfig(limb=0.0))[0] for _ in range(20)]
    assert all(module_stats(x)["modules"] == 2 for x in grown)  # one module, never a limb
    limbs = [mutate(g, rng, only_add, GrowthConfig(limb=1.0))[0] for _ in range(5)]
    assert all(module_stats(x)["modules"] == 3 for x in limbs)
    (tmp_path / "bad.toml").write_text(text.replace("hinge = 0", "core = 1"))
    assert_refused(tol("evolve", "bad.toml", "--db", "b.db", cwd=tmp_path),
                   "reproduction.growth.kinds.core", "not a kind that can be grown")
