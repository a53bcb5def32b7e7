"""The record's promise: every run records the code that made it, every stored result is
checked against the code now, and every replay file scores again with no other flag.

User code is written by the tests into folders of their own, as a researcher's would be.
"""

from __future__ import annotations

import csv
import json
import os
import shlex
import sqlite3
import textwrap
import uuid
from pathlib import Path

import numpy as np
import pytest

from tests.cli import assert_refused, one_generation, tol

SMALL = ["--budget", "12", "--duration", "3", "--quiet"]


def module(folder: Path, source: str, prefix: str = "user") -> str:
    """Write a module of the user's into ``folder`` under a fresh name; returns the name."""
    name = f"{prefix}_{uuid.uuid4().hex[:8]}"
    (folder / f"{name}.py").write_text(textwrap.dedent(source))
    return name


def edit(folder: Path, name: str) -> None:
    path = folder / f"{name}.py"
    path.write_text(path.read_text() + "\n# changed\n")


def task_with_helper(folder: Path) -> tuple[str, str]:
    """A task module that takes its scale from a helper module: (task name, helper)."""
    helper = module(folder, "SCALE = 2.0\n", "helper")
    task = module(folder, f"""
        import numpy as np
        from {helper} import SCALE

        def far(trajectory):
            return SCALE * float(np.linalg.norm(trajectory[-1, :2] - trajectory[0, :2]))
        """, "task")
    return f"{task}:far", helper


@pytest.mark.slow
def test_a_helper_module_of_a_task_is_recorded_and_its_edit_refused_on_resume(tmp_path):
    task, helper = task_with_helper(tmp_path)
    args = ["learn", "gecko7", "--set", f"world.task={task}", "--db", "h.db", *SMALL]
    assert tol(*args, cwd=tmp_path).code == 0
    with sqlite3.connect(tmp_path / "h.db") as con:
        (sources,) = con.execute("SELECT sources FROM learning_runs").fetchone()
        con.execute("UPDATE learning_runs SET status = 'interrupted'")
        con.execute('DELETE FROM trials WHERE "index" >= 6')
    (recorded,) = json.loads(sources)["task"]["helpers"]
    assert recorded["module"] == helper and len(recorded["sha256"]) == 64
    assert recorded["file"] == str((tmp_path / f"{helper}.py").resolve())
    edit(tmp_path, helper)
    assert_refused(tol("learn", "--resume", "1", "--db", "h.db", "--quiet", cwd=tmp_path),
                   f"helper module {helper}", "has changed since")


@pytest.mark.slow
def test_a_scheduled_worlds_terrain_is_recorded_and_checked_on_resume(tmp_path):
    terrain = module(tmp_path, """
        def bumps(spec, seed):
            spec.worldbody.add_geom(name="bump", type=6, size=[0.05, 0.05, 0.01],
                                    pos=[2, 2, 0.01])
        """, "terrain")
    file = tmp_path / "sched.toml"
    file.write_text(one_generation("sched", 1) + f"""
[[world.changes]]
generation = 1
terrain = "{terrain}:bumps"
""")
    run = tol("evolve", file, "--db", "s.db", "--quiet", cwd=tmp_path)
    assert run.code == 0, run.err
    with sqlite3.connect(tmp_path / "s.db") as con:
        (exp_sources,) = con.execute("SELECT sources FROM experiments").fetchone()
        per_run = con.execute("SELECT i.born, r.sources FROM learning_runs r JOIN individuals "
                              "i ON i.id = r.individual_id").fetchall()
    scheduled = json.loads(exp_sources)["terrain, generation 1"]
    assert scheduled["name"] == f"{terrain}:bumps" and len(scheduled["sha256"]) == 64
    terrains = {born: json.loads(s)["terrain"]["name"] for born, s in per_run}
    assert terrains == {0: "flat", 1: f"{terrain}:bumps"}  # each run its own world's code
    edit(tmp_path, terrain)
    more = tol("evolve", file, "--db", "s.db", "--resume", "--generations", "2", cwd=tmp_path)
    assert_refused(more, f"{terrain}:bumps is not the code", "has changed since")


TINY_COMPARISON = """
[compare]
robots = ["gecko7"]
learners = ["LEARNER"]
seeds = [1]
db = "cmp.db"
output = "out"
[learning]
budget = 6
[learning.trial]
duration = 1.0
[execution]
workers = 1
"""

SEARCH = """
    import numpy as np

    class Search:
        phase = "RS"

        def __init__(self, dim, seed):
            self.rng, self.dim = np.random.default_rng(seed), dim
            self.best_x, self.best_y = np.full(dim, 0.5), -np.inf

        def ask(self):
            return self.rng.random((3, self.dim))

        def tell(self, x, y, sim_seconds=None):
            i = int(np.argmax(y))
            if y[i] > self.best_y:
                self.best_x, self.best_y = x[i], float(y[i])

        def best(self):
            return self.best_x, self.best_y

        def record(self):
            return {}
    """


@pytest.mark.slow
def test_a_comparison_never_reuses_runs_of_code_edited_since(tmp_path):
    learner = module(tmp_path, SEARCH, "learner")
    file = tmp_path / "cmp.toml"
    file.write_text(TINY_COMPARISON.replace("LEARNER", f"{learner}:Search"))
    first = tol("compare", file, cwd=tmp_path)
    assert first.code == 0, first.err
    again = tol("compare", file, cwd=tmp_path)
    assert again.code == 0 and "1 runs stored, 0 to run" in again.err, again.err
    edit(tmp_path, learner)
    assert_refused(tol("compare", file, cwd=tmp_path), "stored learning run 1",
                   f"{learner}:Search is not the code")


@pytest.mark.slow
def test_a_learned_file_replays_its_own_trial_with_no_other_flag(tmp_path):
    learned = tol("learn", "gecko7", "--db", "r.db", "-o", "w.json", "--json", *SMALL,
                  cwd=tmp_path)
    assert learned.code == 0, learned.err
    stored = learned.json()["best_fitness"]
    for args in (["w.json"], ["gecko7", "--weights", "w.json"]):  # 3-s trials, not 60-s
        replay = tol("simulate", *args, "--json", cwd=tmp_path).json()
        assert replay["sim_seconds"] == pytest.approx(3.0)
        assert replay["fitness"] == replay["stored_fitness"] == stored
    said = tol("simulate", "w.json", cwd=tmp_path).out
    assert f"stored fitness {stored:.4f}: replayed to every digit" in said
    other = tol("simulate", "w.json", "--duration", "4", "--json", cwd=tmp_path).json()
    assert other["sim_seconds"] == pytest.approx(4.0) and other["stored_fitness"] is None


@pytest.mark.slow
def test_a_learned_file_replays_the_terrain_of_the_trial_that_scored(tmp_path):
    learned = tol("learn", "gecko7", "--db", "r.db", "-o", "w.json", "--json",
                  "--set", "world.terrain=rough", "--set", "world.resample=trial", *SMALL,
                  cwd=tmp_path)
    assert learned.code == 0, learned.err
    replay = tol("simulate", "w.json", "--json", cwd=tmp_path).json()
    assert replay["fitness"] == learned.json()["best_fitness"]


@pytest.mark.slow
def test_a_replay_whose_task_changed_since_is_refused(tmp_path):
    task, helper = task_with_helper(tmp_path)
    learned = tol("learn", "gecko7", "--set", f"world.task={task}", "--db", "t.db",
                  "-o", "w.json", *SMALL, cwd=tmp_path)
    assert learned.code == 0, learned.err
    assert tol("simulate", "w.json", cwd=tmp_path).code == 0
    edit(tmp_path, helper)
    assert_refused(tol("simulate", "w.json", cwd=tmp_path), "replay file w.json",
                   f"helper module {helper}")
    assert_refused(tol("render", "w.json", "-o", "w.png", cwd=tmp_path), "replay file w.json")
    assert not (tmp_path / "w.png").exists()


@pytest.mark.parametrize("change, needle", [
    (lambda d: d["replay"].pop("run"), "replay.run is missing"),
    (lambda d: d["replay"]["run"].update(seed="x"), "replay.run: seed"),
    (lambda d: d["replay"].update(genome={"nodes": 3}), "replay.genome"),
    (lambda d: d.pop("fitness"), "'fitness' is missing"),
    (lambda d: d.update(replay=[1]), "'replay' must be an object"),
])
@pytest.mark.slow
def test_a_malformed_replay_file_is_one_line(tmp_path, change, needle):
    assert tol("learn", "gecko7", "--db", "r.db", "-o", "w.json", *SMALL,
               cwd=tmp_path).code == 0
    data = json.loads((tmp_path / "w.json").read_text())
    change(data)
    (tmp_path / "w.json").write_text(json.dumps(data))
    assert_refused(tol("simulate", "w.json", cwd=tmp_path), "w.json", needle)


def test_the_exports_of_two_databases_never_share_a_folder(tmp_path):
    from tol.db.session import open_database
    from tol.lab.analysis.best import export_folder

    for folder in ("a", "b"):
        (tmp_path / folder).mkdir()
    a = export_folder(open_database(str(tmp_path / "a" / "same.db")), 1)
    b = export_folder(open_database(str(tmp_path / "b" / "same.db")), 1)
    assert a != b and a.parts[:2] == b.parts[:2] == ("database", "best")
    assert a.name == "experiment-1" and a.parent.name.startswith("same-")


def test_made_md_names_tols_own_commit_wherever_it_runs(tmp_path):
    from tol.core.provenance import COMMIT, made_by, versions

    here = Path.cwd()
    try:
        os.chdir(tmp_path)  # a folder outside any git checkout
        line = made_by("tol compare x")
    finally:
        os.chdir(here)
    assert "no git checkout" not in line
    if COMMIT in versions():  # tol runs from its checkout here, as in CI
        assert f"tol commit {versions()[COMMIT]}" in line


def test_tables_show_the_sample_sd_and_say_so(tmp_path):
    from tol.lab.analysis.statistics import SD, sample_sd

    assert sample_sd([1.0, 2.0, 3.0]) == pytest.approx(1.0)  # ddof 0 would give 0.816
    assert np.isnan(sample_sd([1.0])) and np.isnan(sample_sd([]))
    assert SD == "sd (n-1)"
    file = tmp_path / "cmp.toml"
    file.write_text(TINY_COMPARISON.replace('"LEARNER"', '"bo", "ea"')
                    .replace("seeds = [1]", "seeds = [1, 2]"))
    assert tol("compare", file, cwd=tmp_path).code == 0
    table = (tmp_path / "out" / "table.md").read_text()
    assert "mean (sd (n-1)) of each run's best" in table
    with open(tmp_path / "out" / "table.csv") as f:
        (row,) = list(csv.DictReader(f))
    with sqlite3.connect(tmp_path / "cmp.db") as con:
        bests = [b for (b,) in con.execute(
            "SELECT best_fitness FROM learning_runs WHERE learner = 'bo' ORDER BY seed")]
    assert float(row["bo_best_std"]) == pytest.approx(float(np.std(bests, ddof=1)))


GUIDE_LEARNER = """
    import numpy as np

    class FromParents:
        def __init__(self, dim, seed, initial=None):
            self.rng, self.dim, self.first = np.random.default_rng(seed), dim, initial
            self.best_x, self.best_y = np.full(dim, 0.5), -np.inf

        def ask(self):
            if self.first is not None:  # the guide: return it from the first ask, as rows
                first, self.first = self.first, None
                return first
            return self.rng.random((2, self.dim))

        def tell(self, x, y, sim_seconds=None):
            i = int(np.argmax(y))
            if y[i] > self.best_y:
                self.best_x, self.best_y = x[i], float(y[i])

        def best(self):
            return self.best_x, self.best_y
    """


@pytest.mark.slow
def test_a_learner_written_from_the_guide_learns_from_what_newborns_inherit(tmp_path):
    learner = module(tmp_path, GUIDE_LEARNER, "learner")
    file = tmp_path / "guide.toml"
    file.write_text(one_generation("guide", 2).replace(
        "[learning]\n", f'[learning]\nlearner = "{learner}:FromParents"\n')
        + "[reproduction]\ninherit = true\n")
    run = tol("evolve", file, "--db", "g.db", "--quiet", cwd=tmp_path)
    assert run.code == 0, run.err
    with sqlite3.connect(tmp_path / "g.db") as con:
        rows = con.execute("SELECT i.born, i.status, i.initial, t.params FROM individuals i "
                           "JOIN learning_runs r ON r.individual_id = i.id JOIN trials t ON "
                           't.run_id = r.id AND t."index" = 0').fetchall()
    inherited = [(json.loads(init), json.loads(first)) for born, status, init, first in rows
                 if born == 1 and init is not None]
    assert inherited and all(status == "learned" for _, status, _, _ in rows)
    for init, first in inherited:  # each inheriting newborn's first trial is what it got
        assert first == init[0]


HEAVY = """
    from tol.genome.modules import FRONT_SLOT, LEFT_SLOT, ORIENTATIONS, RIGHT_SLOT, SLOTS
    from tol.genome.modules import ModuleKind

    HEAVY = ModuleKind(
        "NAME", parts=("NAME_part",), child_slots=(FRONT_SLOT, LEFT_SLOT, RIGHT_SLOT),
        attach_slots=SLOTS, orientations=ORIENTATIONS, grown_orientations=(0,),
        new_parts=(("NAME_part", (0.041, 0.041, 0.0355), 0.05),))
    """


@pytest.mark.slow
def test_a_module_kind_named_in_a_file_is_recorded_read_by_every_command_and_checked(
        tmp_path):
    from tests.cli import tol_process
    from tol.genome import add_module, new_genome
    from tol.genome.io import genome_to_dict
    from tol.genome.modules import FRONT_SLOT, KINDS, NEW_PARTS

    kind = f"heavy_{uuid.uuid4().hex[:6]}"
    name = module(tmp_path, HEAVY.replace("NAME", kind), "kinds")
    g = new_genome("heavylegs")
    for slot in (1, 2, 3):
        add_module(g, "core", slot, f"h{slot}", "hinge")
        add_module(g, f"h{slot}", FRONT_SLOT, f"b{slot}", kind)
    # written before the kind exists in this process, as a researcher's file would be
    (tmp_path / "heavylegs.json").write_text(json.dumps(genome_to_dict(g)))
    file = tmp_path / "heavy.toml"
    file.write_text(one_generation("heavy", 1).replace(
        'initial = ["gecko7"]', 'initial = ["heavylegs.json"]')
        + f'[body]\nkinds = ["{name}:HEAVY"]\n')
    try:
        run = tol("evolve", file, "--db", "k.db", "--quiet", cwd=tmp_path)
        assert run.code == 0, run.err
        with sqlite3.connect(tmp_path / "k.db") as con:
            (sources,) = con.execute("SELECT sources FROM learning_runs LIMIT 1").fetchone()
        record = json.loads(sources)[f"kind {kind}"]
        assert record["name"] == f"{name}:HEAVY" and len(record["sha256"]) == 64
        assert record["numbers"]["new_parts"] == [[f"{kind}_part", [0.041, 0.041, 0.0355], 0.05]]
        # a fresh process reads the stored genomes and replays the champion from its file
        best = tol_process("db", "best", "k.db", "-n", "1", "--json", cwd=tmp_path)
        assert best.code == 0, best.err
        (row,) = best.json()
        words = shlex.split(row["simulate"])
        replay = tol_process(*words[words.index("tol") + 1:], "--json", cwd=tmp_path)
        assert replay.code == 0, replay.err
        assert replay.json()["fitness"] == row["fitness"]
        # the kind's mass changed: extending the run is refused, naming the kind
        kind_file = tmp_path / f"{name}.py"
        kind_file.write_text(kind_file.read_text().replace("0.05)", "0.08)"))
        more = tol("evolve", file, "--db", "k.db", "--resume", "--generations", "2",
                   cwd=tmp_path)
        assert_refused(more, f"{name}:HEAVY is not the code", "has changed since")
    finally:
        KINDS.unregister(kind)
        NEW_PARTS.pop(f"{kind}_part", None)


WIDE_SEARCH = SEARCH.replace("def __init__(self, dim, seed):",
                             "def __init__(self, dim, seed, width=3):") \
    .replace("self.rng.random((3, self.dim))", "self.rng.random((self.width, self.dim))") \
    .replace("self.rng, self.dim = np.random.default_rng(seed), dim",
             "self.rng, self.dim, self.width = np.random.default_rng(seed), dim, width") \
    .replace("return {}", "return {'width': self.width}")


def test_a_comparison_gives_each_learner_of_ones_own_its_own_options(tmp_path):
    learner = module(tmp_path, WIDE_SEARCH, "learner")
    file = tmp_path / "cmp.toml"
    file.write_text(TINY_COMPARISON.replace('"LEARNER"', f'"bo", "{learner}:Search"')
                    + f'[learning.options."{learner}:Search"]\nwidth = 2\n')
    run = tol("compare", file, cwd=tmp_path)
    assert run.code == 0, run.err
    with sqlite3.connect(tmp_path / "cmp.db") as con:
        records = dict(con.execute("SELECT learner, record FROM learning_runs"))
    assert json.loads(records[f"{learner}:Search"]) == {"width": 2}
    flat = TINY_COMPARISON.replace('"LEARNER"', f'"bo", "{learner}:Search"') \
        + "[learning.options]\nwidth = 2\n"
    file.write_text(flat)
    assert_refused(tol("compare", file, cwd=tmp_path), "learning.options",
                   '[learning.options."module:Class"]')


@pytest.mark.slow
def test_a_champion_of_a_terrain_with_options_replays_on_other_worlds(tmp_path):
    terrain = module(tmp_path, """
        def bumps(spec, seed, height=0.01):
            spec.worldbody.add_geom(name="bump", type=6, size=[0.05, 0.05, height],
                                    pos=[2, 2, height])
        """, "terrain")
    file = tmp_path / "e.toml"
    file.write_text(one_generation("e", 1) + f'[world]\nterrain = "{terrain}:bumps"\n'
                    "[world.options]\nheight = 0.02\n")
    assert tol("evolve", file, "--db", "e.db", "--quiet", cwd=tmp_path).code == 0
    run = tol("db", "best", "e.db", "-n", "1", "--worlds", f"flat,{terrain}:bumps",
              "--export", "best", "--json", cwd=tmp_path)
    assert run.code == 0, run.err
    (row,) = run.json()
    assert row["worlds"][f"{terrain}:bumps"] == row["fitness"]  # its own world, its options
    assert set(row["worlds"]) == {"flat", f"{terrain}:bumps"}
    edit(tmp_path, terrain)  # and a replay after the terrain changed is refused, storing none
    before = sqlite3.connect(tmp_path / "e.db").execute(
        "SELECT COUNT(*) FROM world_replays").fetchone()
    assert_refused(tol("db", "best", "e.db", "-n", "1", "--worlds", f"{terrain}:bumps",
                       "--export", "b2", cwd=tmp_path), f"{terrain}:bumps is not the code")
    after = sqlite3.connect(tmp_path / "e.db").execute(
        "SELECT COUNT(*) FROM world_replays").fetchone()
    assert before == after and not (tmp_path / "b2").exists()


@pytest.mark.slow
def test_changed_code_accepted_on_request_is_said_recorded_and_tabled(tmp_path):
    task, helper = task_with_helper(tmp_path)
    args = ["learn", "gecko7", "--set", f"world.task={task}", "--db", "a.db", *SMALL]
    assert tol(*args, cwd=tmp_path).code == 0
    with sqlite3.connect(tmp_path / "a.db") as con:
        con.execute("UPDATE learning_runs SET status = 'interrupted'")
        con.execute('DELETE FROM trials WHERE "index" >= 6')
    edit(tmp_path, helper)
    resume = ["learn", "--resume", "1", "--db", "a.db", "--quiet"]
    assert_refused(tol(*resume, cwd=tmp_path), f"helper module {helper}")
    accepted = tol(*resume, "--accept-changed-code", cwd=tmp_path)
    assert accepted.code == 0, accepted.err
    assert "accepted (--accept-changed-code)" in accepted.err
    with sqlite3.connect(tmp_path / "a.db") as con:
        (sources,) = con.execute("SELECT sources FROM learning_runs").fetchone()
    sources = json.loads(sources)
    (old,) = sources["replaced"]
    then = {h["module"]: h["sha256"] for h in old["task"]["helpers"]}
    now = {h["module"]: h["sha256"] for h in sources["task"]["helpers"]}
    assert then[helper] != now[helper]  # both codes recorded
    # a comparison that reuses a run of changed code says so in its table
    learner = module(tmp_path, SEARCH, "learner")
    file = tmp_path / "cmp.toml"
    file.write_text(TINY_COMPARISON.replace("LEARNER", f"{learner}:Search"))
    assert tol("compare", file, cwd=tmp_path).code == 0
    edit(tmp_path, learner)
    again = tol("compare", file, "--accept-changed-code", cwd=tmp_path)
    assert again.code == 0, again.err
    table = (tmp_path / "out" / "table.md").read_text()
    assert "1 of the runs went on after code of the user's changed" in table


def test_no_output_of_tol_holds_a_database_password(tmp_path):
    from tol.core.streams import redacted

    url = "postgresql+psycopg2://tol:SECRET@127.0.0.1:1/none"
    run = tol("db", "summary", url)
    assert run.code == 2 and "SECRET" not in run.out + run.err
    assert "postgresql+psycopg2://tol:***@127.0.0.1:1/none" in run.err
    learn = tol("learn", "gecko7", "--db", url, *SMALL)
    assert learn.code != 0 and "SECRET" not in learn.out + learn.err
    assert redacted('{"db": "postgresql://u:p@h/d", "x": "a://b@c"}') == \
        '{"db": "postgresql://u:***@h/d", "x": "a://b@c"}'


@pytest.mark.slow
def test_a_folder_output_never_replaces_or_deletes_files_it_did_not_write(tmp_path):
    assert tol("learn", "gecko7", "--db", "r.db", *SMALL, cwd=tmp_path).code == 0
    out = tmp_path / "tables"
    export = ["db", "export", "r.db", "-o", "tables"]
    assert tol(*export, cwd=tmp_path).code == 0
    assert tol(*export, cwd=tmp_path).code == 0  # tol's own folder: replaced whole
    (out / "sub").mkdir()
    (out / "sub" / "mine.txt").write_text("my notes")
    (out / "trials.csv").write_text("my own edit")
    refused = tol(*export, cwd=tmp_path)
    assert_refused(refused, "holds files tol did not write there", "sub/mine.txt",
                   "trials.csv")
    assert (out / "sub" / "mine.txt").read_text() == "my notes"
    assert (out / "trials.csv").read_text() == "my own edit"
    (tmp_path / "elsewhere").mkdir()
    (tmp_path / "link").symlink_to(tmp_path / "elsewhere")
    assert tol("db", "export", "r.db", "-o", "link", cwd=tmp_path).code == 0
    assert (tmp_path / "link").is_symlink() and (tmp_path / "elsewhere" / "trials.csv").exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # nothing stray
    (tmp_path / "a_file").write_text("mine")
    assert_refused(tol("db", "export", "r.db", "-o", "a_file", cwd=tmp_path),
                   "cannot write a_file: it is a file, and tol replaces only folders")


@pytest.mark.slow
def test_a_study_never_reuses_experiments_of_code_edited_since_and_says_what_changed(
        tmp_path):
    from tests.cli import tiny_experiment

    terrain = module(tmp_path, """
        def bumps(spec, seed):
            spec.worldbody.add_geom(name="bump", type=6, size=[0.05, 0.05, 0.01],
                                    pos=[2, 2, 0.01])
        """, "terrain")
    (tmp_path / "arm.toml").write_text(tiny_experiment(
        "arm", seed=None, size=2, random_modules=(4, 6), budget=2, duration=1.0,
        switch_after=1, workers=None, generations=1,
        extra=f'[[world.changes]]\ngeneration = 1\nterrain = "{terrain}:bumps"\n'))
    file = tmp_path / "s.toml"
    file.write_text('[study]\nexperiments = ["arm.toml"]\nseeds = [1]\ndb = "s.db"\n'
                    'output = "out"\n[execution]\nworkers = 1\n')
    first = tol("study", file, cwd=tmp_path)
    assert first.code == 0, first.err
    table = (tmp_path / "out" / "table.md").read_text()
    assert "The world of arm changes (at generation 1), its survivors re-scored" in table
    edit(tmp_path, terrain)
    assert_refused(tol("study", file, cwd=tmp_path), "stored experiment 'arm-seed1'",
                   f"{terrain}:bumps is not the code")
