"""Selection, survival and reproduction operators as parts: tol's own on one registry,
the user's found by name, recorded, checked, and refused in one line when they misbehave."""

from __future__ import annotations

import json
import sqlite3
import textwrap
import uuid
from pathlib import Path

import numpy as np
import pytest

from tests.cli import assert_refused, one_generation, tol


def module(folder: Path, source: str) -> str:
    name = f"sel_{uuid.uuid4().hex[:8]}"
    (folder / f"{name}.py").write_text(textwrap.dedent(source))
    return name


def experiment(folder: Path, extra: str, name: str = "sel") -> Path:
    file = folder / f"{name}.toml"
    base = one_generation(name, 4).replace("generations = 1", "generations = 2")
    file.write_text(base.replace("[population]", extra + "\n[population]", 1)
                    if extra.startswith("[selection]") else base + extra)
    return file


def members(db: Path, sql: str) -> list[tuple]:
    with sqlite3.connect(db) as con:
        return con.execute(sql).fetchall()


def test_the_built_in_parts_are_listed_by_the_registries():
    from tol.evolution.config import CROSSOVERS, OPERATORS, PARENTS, SURVIVORS, MutationConfig

    assert PARENTS.names() == ("tournament", "roulette", "uniform")
    assert SURVIVORS.names() == ("generational", "steady-state")
    assert CROSSOVERS.names() == ("subtree",)
    # each registered mutation brings its probability setting, in the order children draw
    assert OPERATORS.names() == ("add", "remove", "orientation", "swap")
    assert MutationConfig() == MutationConfig(add=0.3, remove=0.15, orientation=0.2, swap=0.15)


@pytest.mark.slow
@pytest.mark.parametrize("parents", ["roulette", "uniform"])
def test_built_in_parent_selections_run_and_are_recorded(tmp_path, parents):
    file = experiment(tmp_path, f'[selection]\nparents = "{parents}"\n')
    run = tol("evolve", file, "--db", "p.db", "--quiet", cwd=tmp_path)
    assert run.code == 0, run.err
    ((sources,),) = members(tmp_path / "p.db", "SELECT sources FROM experiments")
    assert json.loads(sources)["parents"] == {"name": parents}


@pytest.mark.slow
def test_a_selection_of_ones_own_is_used_recorded_and_checked_on_resume(tmp_path):
    name = module(tmp_path, """
        def youngest(pool, rng, selection):
            # the most recently born, ties by the generator: documented as rng-only
            newest = max(m.born for m in pool)
            young = [m for m in pool if m.born == newest]
            return young[int(rng.integers(len(young)))]

        def oldest_first(parents, children, size, selection):
            return sorted([*parents, *children], key=lambda m: (m.born, m.key))[:size]
        """)
    file = experiment(tmp_path, f'[selection]\nparents = "{name}:youngest"\n'
                      f'survivors = "{name}:oldest_first"\nelitism = 3\n')
    run = tol("evolve", file, "--db", "s.db", "--quiet", cwd=tmp_path)
    assert run.code == 0, run.err
    final = members(tmp_path / "s.db", "SELECT i.born FROM population p JOIN individuals i "
                    "ON i.id = p.individual_id WHERE p.generation = 2")
    assert sorted(b for (b,) in final) == [0, 0, 0]  # oldest first: generation 0 stays
    ((sources,),) = members(tmp_path / "s.db", "SELECT sources FROM experiments")
    recorded = json.loads(sources)
    assert recorded["parents"]["name"] == f"{name}:youngest"
    assert len(recorded["survivors"]["sha256"]) == 64
    source = tmp_path / f"{name}.py"
    source.write_text(source.read_text() + "\n# changed\n")
    more = tol("evolve", file, "--db", "s.db", "--resume", "--generations", "3",
               cwd=tmp_path)
    assert_refused(more, f"{name}:youngest is not the code")  # the first part checked


@pytest.mark.parametrize(("body", "needle"), [
    ("def f(pool, rng, selection):\n    return pool[0].key\n",
     "returned 'g0-i0', not a member of the population"),
    ("def f(pool, rng, selection):\n    raise ValueError('no')\n",
     "failed (ValueError: no)"),
])
def test_a_parent_selection_that_misbehaves_is_one_line(tmp_path, body, needle):
    name = module(tmp_path, body)
    file = experiment(tmp_path, f'[selection]\nparents = "{name}:f"\n')
    assert_refused(tol("evolve", file, "--db", "b.db", "--quiet", cwd=tmp_path),
                   f"parent selection {name}:f", needle)
    ((status,),) = members(tmp_path / "b.db", "SELECT status FROM experiments")
    assert status == "failed"  # recorded, generation 0 kept


@pytest.mark.parametrize(("body", "needle"), [
    ("def f(parents, children, size, selection):\n    return parents[:1]\n",
     "returned 1 members (1 distinct); the population takes 3"),
    ("def f(parents, children, size, selection):\n    return [parents[0]] * size\n",
     "(1 distinct)"),
    ("def f(parents, children, size, selection):\n    return 'best'\n",
     "returned 'best', not a list of members"),
])
@pytest.mark.slow
def test_a_survivor_selection_that_misbehaves_is_one_line(tmp_path, body, needle):
    name = module(tmp_path, body)
    file = experiment(tmp_path, f'[selection]\nsurvivors = "{name}:f"\n')
    assert_refused(tol("evolve", file, "--db", "b.db", "--quiet", cwd=tmp_path),
                   f"survivor selection {name}:f", needle)


def test_unknown_selections_are_refused_before_anything_is_stored(tmp_path):
    file = experiment(tmp_path, '[selection]\nparents = "lottery"\n')
    assert_refused(tol("evolve", file, "--db", "u.db", cwd=tmp_path),
                   "selection.parents", "unknown parent selection 'lottery'", "tournament")
    assert not (tmp_path / "u.db").exists()
    name = module(tmp_path, "x = 1\n")
    file = experiment(tmp_path, f'[selection]\nsurvivors = "{name}:x"\n')
    assert_refused(tol("evolve", file, "--db", "u.db", cwd=tmp_path), "is not callable")
    assert not (tmp_path / "u.db").exists()


OPERATOR = """
    def double_tail(genome, rng):
        # a brick on the front of the core when that slot is free
        from tol.genome import add_module
        from tol.genome.graph import children_by_slot, root_of
        root = root_of(genome)
        if 1 not in children_by_slot(genome, root):
            add_module(genome, root, 1, f"extra{int(rng.integers(1000))}", "brick")
        return genome

    def broken(genome, rng):
        return None

    def first_parent_with_a_tail(a, b, rng):
        # the first parent, and a brick on the core's front when it is free
        return double_tail(a.copy(), rng)

    def no_child(a, b, rng):
        return "child"
    """


@pytest.mark.slow
def test_an_operator_of_ones_own_changes_children_and_is_named_in_their_origin(tmp_path):
    name = module(tmp_path, OPERATOR)
    file = experiment(tmp_path, f'[reproduction.operators]\n"{name}:double_tail" = 1.0\n')
    run = tol("evolve", file, "--db", "o.db", "--quiet", cwd=tmp_path)
    assert run.code == 0, run.err
    origins = [o for (o,) in members(tmp_path / "o.db",
                                     "SELECT origin FROM individuals WHERE born > 0")]
    assert origins and all(f"{name}:double_tail" in o for o in origins)
    ((sources,),) = members(tmp_path / "o.db", "SELECT sources FROM experiments")
    assert f"operator {name}:double_tail" in json.loads(sources)


def test_an_operator_that_returns_no_genome_is_one_line(tmp_path):
    name = module(tmp_path, OPERATOR)
    file = experiment(tmp_path, f'[reproduction.operators]\n"{name}:broken" = 1.0\n')
    assert_refused(tol("evolve", file, "--db", "o.db", "--quiet", cwd=tmp_path),
                   f"reproduction operator {name}:broken returned NoneType, not a genome")
    bad = experiment(tmp_path, f'[reproduction.operators]\n"{name}:broken" = 1.5\n', "bad")
    assert_refused(tol("evolve", bad, "--db", "q.db", cwd=tmp_path),
                   "a probability from 0 to 1")


@pytest.mark.slow
def test_a_crossover_of_ones_own_makes_the_crossed_children_and_is_recorded(tmp_path):
    name = module(tmp_path, OPERATOR)
    fn = f"{name}:first_parent_with_a_tail"
    file = experiment(tmp_path, f'[reproduction]\ncrossover = 1.0\nrecombination = "{fn}"\n'
                      '[reproduction.mutation]\nadd = 0.0\nremove = 0.0\norientation = 0.0\n'
                      'swap = 0.0\n')
    run = tol("evolve", file, "--db", "x.db", "--quiet", cwd=tmp_path)
    assert run.code == 0, run.err
    ((sources,),) = members(tmp_path / "x.db", "SELECT sources FROM experiments")
    assert json.loads(sources)["crossover"]["name"] == fn
    from tol.genome.graph import children_by_slot, root_of
    from tol.genome.io import genome_from_dict

    children = members(tmp_path / "x.db", "SELECT g.graph FROM individuals i JOIN genomes g "
                       "ON g.id = i.genome_id WHERE i.born > 0")
    def front_of_core(graph: str) -> bool:
        g = genome_from_dict(json.loads(graph))
        return 1 in children_by_slot(g, root_of(g))

    assert children and all(front_of_core(graph) for (graph,) in children)
    bad = experiment(tmp_path, f'[reproduction]\ncrossover = 1.0\nrecombination = '
                     f'"{name}:no_child"\n', "bad")
    assert_refused(tol("evolve", bad, "--db", "y.db", "--quiet", cwd=tmp_path),
                   f"crossover {name}:no_child returned str, not a genome")


def test_tols_own_operators_are_set_in_their_table_not_among_the_users(tmp_path):
    file = experiment(tmp_path, '[reproduction.operators]\nadd = 0.5\n')
    assert_refused(tol("evolve", file, "--db", "o.db", cwd=tmp_path),
                   "tol's own operator: its probability is mutation.add")


def test_the_default_tournament_draws_as_it_always_did():
    """The paper's selection is unchanged to the draw: the same entrants from the same
    generator as the tournament before selection became a part."""
    from tol.evolution.config import SelectionConfig
    from tol.evolution.selection import Member, pick_parents

    pool = [Member(i, f"g0-i{i}", f, 0, 5, 2, 2, 2, (None, None), "random")
            for i, f in enumerate([0.3, 0.9, 0.1, 0.5])]
    rng = np.random.default_rng(7)
    a, b = pick_parents(SelectionConfig(), pool, rng)
    expect = np.random.default_rng(7)
    first = max((pool[int(i)] for i in expect.integers(4, size=2)),
                key=lambda m: m.fitness)
    rest = [m for m in pool if m.id != first.id]
    second = max((rest[int(i)] for i in expect.integers(3, size=2)), key=lambda m: m.fitness)
    assert (a, b) == (first, second)


# -- quality diversity: MAP-Elites -----------------------------------------------------------

MAP_ELITES = ('[selection]\nmode = "map_elites"\nparents = "uniform"\n[selection.archive]\n'
              'descriptors = ["limbs", "hinges"]\nbins = [4, 6]\nlow = [0, 0]\nhigh = [4, 12]\n')


def _cell(limbs: int, hinges: int) -> int:
    """The grid cell of these traits, by the archive's rule (edges clip), row-major."""
    i = min(max(int(limbs / 4 * 4), 0), 3)
    j = min(max(int(hinges / 12 * 6), 0), 5)
    return i * 6 + j


@pytest.mark.slow
def test_map_elites_keeps_the_fittest_of_each_cell_and_resumes_exactly(tmp_path):
    file = experiment(tmp_path, MAP_ELITES, "qd")
    run = tol("evolve", file, "--db", "qd.db", "--quiet", "--json", cwd=tmp_path)
    assert run.code == 0, run.err
    gens = run.json()["generations"]
    assert all(0 < g["coverage"] <= 1 and g["qd_score"] > 0 for g in gens)
    assert all(g["coverage"] == g["size"] / 24 for g in gens)
    born = members(tmp_path / "qd.db", "SELECT id, born, fitness, limbs, hinges FROM individuals "
                   "WHERE fitness IS NOT NULL")
    archive = members(tmp_path / "qd.db", "SELECT generation, individual_id, cell FROM population")
    for gen in {g for g, _, _ in archive}:
        cells = {c: i for g, i, c in archive if g == gen}
        assert len(cells) == len([1 for g, _, _ in archive if g == gen])  # one per cell
        so_far = [b for b in born if b[1] <= gen]
        for c in {_cell(b[3], b[4]) for b in so_far}:  # every cell reached is filled ...
            fittest = max(b[2] for b in so_far if _cell(b[3], b[4]) == c)
            elite = next(b for b in born if b[0] == cells[c])
            assert _cell(elite[3], elite[4]) == c and elite[2] == fittest  # ... by its best
    half = experiment(tmp_path, MAP_ELITES, "qd").read_text().replace("generations = 2",
                                                                       "generations = 1")
    (tmp_path / "half.toml").write_text(half)
    assert tol("evolve", "half.toml", "--db", "r.db", "--quiet", cwd=tmp_path).code == 0
    more = tol("evolve", "half.toml", "--db", "r.db", "--resume", "--generations", "2",
               "--quiet", cwd=tmp_path)
    assert more.code == 0, more.err
    assert members(tmp_path / "r.db", "SELECT generation, individual_id, cell FROM "
                   "population ORDER BY 1, 3") == sorted(archive, key=lambda r: (r[0], r[2]))
    report = tol("report", "qd.db", "-o", "rep", cwd=tmp_path)
    assert report.code == 0, report.err
    page = (tmp_path / "rep" / "index.html").read_text()
    assert "<h2>The archive</h2>" in page and "QD-score" in page
    assert (tmp_path / "rep" / "archive.png").stat().st_size > 0


@pytest.mark.parametrize(("old", "new", "needle"), [
    ('["limbs", "hinges"]', '["legs", "hinges"]',
     "selection.archive.descriptors: 'legs' is not a body trait"),
    ("bins = [4, 6]", "bins = [4]", "selection.archive.bins: one per descriptor (2)"),
    ("low = [0, 0]", "low = [0, 12]", "selection.archive.high: each must be above its low"),
])
def test_a_grid_no_archive_can_have_is_refused_before_anything_is_stored(tmp_path, old, new,
                                                                          needle):
    file = experiment(tmp_path, MAP_ELITES.replace(old, new), "bad")
    assert_refused(tol("evolve", file, "--db", "b.db", cwd=tmp_path), needle)
    assert not (tmp_path / "b.db").exists()
