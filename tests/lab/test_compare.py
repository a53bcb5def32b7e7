"""``tol compare``: the BEA vs BO vs EA table and figures from one command."""

from __future__ import annotations

import csv
import json
import sqlite3

import cv2
import pytest

from tests import faults
from tests.cli import assert_refused, tol, tol_started


def write(tmp_path, body: str):
    path = tmp_path / "cmp.toml"
    path.write_text(body.replace("TMP", str(tmp_path)))
    return path


TINY = """
[compare]
robots = ["gecko7"]
seeds = [1, 2]
db = "TMP/cmp.db"
output = "TMP/out"
[learning]
budget = 14
[learning.trial]
duration = 2.0
[learning.bea]
switch_after = 10
[execution]
workers = 2
"""


@pytest.mark.slow
def test_compare_writes_table_and_figures_and_reuses_runs(tmp_path):
    path = write(tmp_path, TINY)
    run = tol("compare", path)
    assert run.code == 0, run.err
    assert "0 runs stored, 6 to run" in run.err
    assert "done (6/6, " in run.err and "left)" in run.err
    out = tmp_path / "out"
    md = (out / "table.md").read_text()
    assert "| gecko7 |" in md and "BEA/BO fitness" in md
    with open(out / "table.csv") as f:
        (row,) = list(csv.DictReader(f))
    for key in ("fitness_bea_over_bo", "fitness_bea_over_ea", "time_bea_over_bo",
                "time_bea_over_ea", "bea_best", "bo_best", "ea_best", "bo_simulation_seconds",
                "bo_learner_seconds", "ea_seconds_per_trial", "bo_late_learner_seconds"):
        assert row[key] != ""
    assert float(row["bo_seconds"]) == pytest.approx(
        float(row["bo_simulation_seconds"]) + float(row["bo_learner_seconds"]))
    assert "Seeds 1, 2; 14 evaluations of 2 s" in md and "learner share" in md
    assert "over the last 2 evaluations" in md and float(row["bo_late_learner_seconds"]) > 0
    img = cv2.imread(str(out / "gecko7.png"))
    assert img is not None and img.shape[0] > 200
    again = tol("compare", path)
    assert again.code == 0 and "6 runs stored, 0 to run" in again.err
    # a comparison killed mid-run: its unfinished run continues from its trials
    with sqlite3.connect(tmp_path / "cmp.db") as con:
        con.execute("DELETE FROM trials WHERE run_id = 2 AND \"index\" >= 9")
        con.execute("UPDATE learning_runs SET status = 'running' WHERE id = 2")
    resumed = tol("compare", path)
    assert resumed.code == 0 and "5 runs stored, 1 to run (1 resumed)" in resumed.err
    with sqlite3.connect(tmp_path / "cmp.db") as con:
        assert con.execute("SELECT COUNT(*) FROM trials WHERE run_id = 2").fetchone()[0] == 14
        assert con.execute("SELECT COUNT(*) FROM learning_runs").fetchone()[0] == 6
        starts = dict(con.execute("SELECT id, starts FROM learning_runs"))
    # each stretch of a run says where and beside what it ran: the resumed one ran twice
    assert {i: len(json.loads(s)) for i, s in starts.items()} == {i: 2 if i == 2 else 1
                                                                  for i in starts}
    first = json.loads(starts[1])[0]
    assert set(first) == {"host", "cores", "load", "at", "versions"} and first["cores"] >= 1
    # and with what code: a stretch under another tol is named by the report
    resumed_first = json.loads(starts[2])
    resumed_first[0]["versions"] = {**resumed_first[0]["versions"], "tol": "0.0.9"}
    with sqlite3.connect(tmp_path / "cmp.db") as con:
        con.execute("UPDATE learning_runs SET starts = ? WHERE id = 2",
                    (json.dumps(resumed_first),))
    assert tol("compare", path, "--report-only").code == 0
    made = (out / "made.md").read_text()
    assert "Its 6 runs recorded: " in made and "tol 0.0.9" in made
    # made in one stretch on this machine: the time ratios are shown, the load beside them
    assert row["bea_load_at_start"] != "" and "| load at start |" in md


def test_time_ratios_are_shown_only_for_runs_made_side_by_side():
    from datetime import datetime, timedelta

    from tol.lab.comparison.stats import side_by_side

    t = datetime(2026, 1, 1)
    h = timedelta(hours=1)

    def runs(*spans, hosts=("a",)):
        return {"spans": [(t + s * h, t + e * h) for s, e in spans], "hosts": set(hosts)}

    assert side_by_side(runs((0, 1), (1, 2)), runs((0.5, 3)))  # one stretch, chained
    assert not side_by_side(runs((0, 1)), runs((5, 6)))  # days apart: a gap between them
    assert not side_by_side(runs((0, 1)), runs((0, 1), hosts=("b",)))  # another machine
    assert side_by_side(runs((0, 1), hosts=()), runs((0, 1)))  # starts not recorded: by time


@pytest.mark.slow
def test_compare_refuses_bad_files(tmp_path):
    assert_refused(tol("compare", write(tmp_path, TINY + "colour = 3\n")), "unknown key",
                   "execution.colour")
    assert_refused(tol("compare", write(tmp_path, TINY.replace("budget = 14", "budget = 0"))),
                   "learning.budget")
    assert_refused(tol("compare", write(tmp_path, TINY.replace("[learning.bea]",
                                                               "[learning.bea]\nswich = 1"))),
                   "learning.bea.swich: unknown key")
    assert_refused(tol("compare", write(tmp_path, TINY.replace('"gecko7"', '"nobody"'))),
                   "nobody")
    assert_refused(tol("compare", write(tmp_path, TINY.replace("seeds = [1, 2]",
                                                               'seeds = "x"'))), "compare.seeds")
    assert_refused(tol("compare", tmp_path / "missing.toml"), "no such")


@pytest.mark.slow
def test_compare_reports_where_the_gain_rule_switched(tmp_path):
    body = TINY.replace("seeds = [1, 2]", 'seeds = [1]\nlearners = ["bea"]') \
        .replace("budget = 14", "budget = 60") \
        .replace("switch_after = 10",
                 'switch = "gain"\nswitch_after = 50\nmin_bo = 20\nwindow = 10')
    run = tol("compare", write(tmp_path, body))
    assert run.code == 0, run.err
    with open(tmp_path / "out" / "table.csv") as f:
        (row,) = list(csv.DictReader(f))
    switched = float(row["bea_switch_at_mean"])
    assert 20 <= switched <= 50
    md = (tmp_path / "out" / "table.md").read_text()
    assert f"Switched after (mean, min-max evaluations): BEA on gecko7 {switched:.0f}" in md


@pytest.mark.slow
def test_kill_9_of_compare_leaves_no_worker_behind(tmp_path):
    """The workers watch their parent: killed with SIGKILL mid-run (once trials are being
    stored), the comparison leaves no process behind within 10 s."""
    import os
    import signal
    import time


    path = write(tmp_path, TINY.replace("budget = 14", "budget = 400"))
    main = tol_started("compare", path)

    def stored() -> int:
        try:
            with sqlite3.connect(tmp_path / "cmp.db") as con:
                return con.execute("SELECT COUNT(*) FROM trials").fetchone()[0]
        except sqlite3.OperationalError:
            return 0

    def alive() -> list[int]:
        return faults.processes_naming(path)

    deadline = time.monotonic() + 120
    while stored() < 10 and time.monotonic() < deadline:
        time.sleep(0.2)
    assert len(alive()) >= 3  # the main process and its two workers
    os.kill(main.pid, signal.SIGKILL)
    main.wait()
    deadline = time.monotonic() + 10
    while alive() and time.monotonic() < deadline:
        time.sleep(0.2)
    assert alive() == []


@pytest.mark.slow
def test_a_bea_run_starts_from_the_stored_bo_run_of_its_seed(tmp_path):
    """The BEA's BO phase is BO's: a comparison that has the BO run copies its trials up to
    the switch (decided on them) and simulates only the ES phase."""
    from tests.cli import tol
    from tol.learn.base import BEAConfig
    from tol.learn.config import RunConfig
    from tol.learn.learners.bea import switch_point

    bo = TINY.replace("seeds = [1, 2]", 'seeds = [1]\nlearners = ["bo"]') \
        .replace("budget = 14", "budget = 40").replace("workers = 2", "workers = 1")
    assert tol("compare", write(tmp_path, bo)).code == 0
    gain = bo.replace('learners = ["bo"]', 'learners = ["bea"]').replace(
        "switch_after = 10", 'switch = "gain"\nswitch_after = 40\nmin_bo = 15\nwindow = 10')
    run = tol("compare", write(tmp_path, gain))
    assert run.code == 0, run.err
    with sqlite3.connect(tmp_path / "cmp.db") as con:
        (bo_id,), (bea_id,) = con.execute("SELECT id FROM learning_runs ORDER BY id").fetchall()
        trials = 'SELECT params, fitness, phase FROM trials WHERE run_id = ? ORDER BY "index"'
        bo_trials, bea_trials = (con.execute(trials, (i,)).fetchall() for i in (bo_id, bea_id))
        costs = con.execute('SELECT fitness, wall_sim_seconds + wall_learner_seconds, '
                            'wall_sim_seconds FROM trials WHERE run_id = ? ORDER BY "index"',
                            (bo_id,)).fetchall()
        (record,) = con.execute("SELECT record FROM learning_runs WHERE id = ?",
                                (bea_id,)).fetchone()
    rule = BEAConfig(switch="gain", switch_after=40, min_bo=15, window=10)
    fitness, seconds, sims = ([c[k] for c in costs] for k in range(3))
    at = switch_point(rule, RunConfig().learning.bo.initial_samples, fitness, seconds, sims)
    assert at is not None and json.loads(record) == {"switch_at": at}
    assert bea_trials[:at] == bo_trials[:at] and len(bea_trials) == 40
    assert {p for _, _, p in bea_trials[at:]} == {"EA"}


@pytest.mark.slow
def test_a_comparison_sets_its_learner_against_the_same_learner_in_other_files(tmp_path):
    """``compare.against``: the BEA of one file (a fixed switch) beside the BEA of another
    (the gain rule), paired by seed, in the table and against.json."""
    fixed = TINY.replace("seeds = [1, 2]", 'seeds = [1, 2]\nlearners = ["bea"]') \
        .replace("TMP/out", "TMP/fixed").replace("budget = 14", "budget = 8") \
        .replace("switch_after = 10", "switch_after = 4")
    (tmp_path / "fixed.toml").write_text(fixed.replace("TMP", str(tmp_path)))
    gain = fixed.replace("TMP/fixed", "TMP/gain").replace(
        "switch_after = 4", 'switch = "gain"\nswitch_after = 6\nwindow = 2\nmin_bo = 3') \
        .replace("[compare]", '[compare]\nagainst = ["fixed.toml"]')
    path = write(tmp_path, gain)
    assert tol("compare", tmp_path / "fixed.toml").code == 0
    run = tol("compare", path, cwd=tmp_path)
    assert run.code == 0, run.err
    found = json.loads((tmp_path / "gain" / "against.json").read_text())
    per = found["bea"]["gecko7"]
    assert set(per["settings"]) == {"cmp", "fixed"}
    assert per["settings"]["fixed"]["switch_at"] == [4, 4] and per["settings"]["fixed"]["rule"] \
        == "the BEA switches after 4 evaluations"
    assert all(3 <= s <= 6 for s in per["settings"]["cmp"]["switch_at"])
    (test,) = per["tests"]
    assert test["a"] == "cmp" and test["b"] == "fixed" and "p_wilcoxon" in test
    md = (tmp_path / "gain" / "table.md").read_text()
    assert "## BEA under other settings" in md \
        and "| gecko7 | fixed | the BEA switches after 4 evaluations |" in md \
        and "### gecko7: BEA under each setting" in md
    made = (tmp_path / "gain" / "made.md").read_text()
    assert made.startswith("Made by `tol compare cmp` (") and "Its 2 runs recorded: tol " in made
    assert tol("compare", path, "--report-only", cwd=tmp_path).code == 0
    assert (tmp_path / "gain" / "made.md").read_text().startswith(
        "Made by `tol compare --report-only cmp` (")
    assert_refused(tol("compare", write(tmp_path, gain.replace("fixed.toml", "nowhere.toml"))),
                   "against")


@pytest.mark.slow  # processes of their own
def test_ctrl_c_in_a_comparison_marks_its_runs_interrupted_and_says_how_to_go_on(tmp_path):
    """Ctrl-C reaches the command and its worker processes (the whole process group) at
    the commit that brings a run to 10 trials."""
    import signal

    path = write(tmp_path, TINY.replace("budget = 14", "budget = 40"))
    stopped = faults.run_signalled("compare", path, sig=signal.SIGINT, after_trials=10,
                                   again=True)
    assert stopped.returncode == 130 and "Traceback" not in stopped.stderr, stopped.stderr
    assert stopped.stderr.strip().splitlines()[-1] == f"interrupted: continue with tol " \
        f"compare {path}"
    with sqlite3.connect(tmp_path / "cmp.db") as con:
        statuses = {s for (s,) in con.execute("SELECT status FROM learning_runs")}
    assert "interrupted" in statuses and "running" not in statuses
    assert tol("compare", path).code == 0  # and the command it printed goes on


@pytest.mark.slow
def test_a_comparison_reuses_stored_runs_of_the_same_body_only(tmp_path):
    """A genome file edited under the same name is another body: its runs are run anew,
    not tabled from the old body's."""
    from tol.genome.io import load_genome, save_genome

    genome = tmp_path / "gecko7.json"
    save_genome(load_genome("gecko7"), genome)
    body = TINY.replace('robots = ["gecko7"]', f'robots = ["{genome}"]').replace(
        "seeds = [1, 2]", 'seeds = [1]\nlearners = ["ea"]').replace("workers = 2",
                                                                    "workers = 1")
    path = write(tmp_path, body)
    assert tol("compare", path).code == 0
    again = tol("compare", path)
    assert "1 runs stored, 0 to run" in again.err
    g = load_genome(genome)
    leaf = next(n for n in g.nodes if g.out_degree(n) == 0 and n != "core")
    g.remove_node(leaf)
    save_genome(g, genome)
    edited = tol("compare", path)
    assert edited.code == 0, edited.err
    assert "0 runs stored, 1 to run" in edited.err


def test_committed_results_are_not_replaced_unasked(tmp_path):
    """Inside a clone, a shipped comparison's default output holds committed files: a run
    refuses to write over them before any work, unless --replace-results."""
    import subprocess

    results = tmp_path / "results" / "mine"
    results.mkdir(parents=True)
    (results / "table.md").write_text("the committed table\n")
    git = ["git", "-C", str(tmp_path), "-c", "user.name=t", "-c", "user.email=t@t"]
    subprocess.run([*git, "init", "-q"], check=True)
    subprocess.run([*git, "add", "."], check=True)
    subprocess.run([*git, "commit", "-qm", "results"], check=True)
    (tmp_path / "mine.toml").write_text('[compare]\nrobots = ["gecko7"]\nlearners = ["bo"]\n'
                                        'seeds = [1]\noutput = "results/mine"\n'
                                        'db = "mine.db"\n')
    assert_refused(tol("compare", "mine.toml", cwd=tmp_path),
                   "results/mine holds committed results (1 files in git)",
                   "--replace-results")
    assert (results / "table.md").read_text() == "the committed table\n"
    assert not (tmp_path / "mine.db").exists()
    # asked: it goes on (here to the missing database of --report-only)
    assert_refused(tol("compare", "mine.toml", "--report-only", "--replace-results",
                       cwd=tmp_path), "mine.db does not exist")
