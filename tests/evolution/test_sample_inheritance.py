"""Inherited samples: a child's learning opens with its parents' best trials (de Bruin et
al.'s re-evaluation), carried over onto its brain by the joints' places."""

from __future__ import annotations

import json
import sqlite3

import numpy as np
import pytest

from tests.cli import assert_refused, one_generation, tol


@pytest.mark.slow
@pytest.mark.parametrize("mode", ["samples", "both"])
def test_children_learn_first_from_their_parents_best_trials(tmp_path, mode):
    text = one_generation(mode, 4).replace("[learning]", f'[reproduction]\ninherit = "{mode}"\n'
                                           "samples = 2\n[learning]").replace(
        "budget = 6", "budget = 8").replace("switch_after = 4", "switch_after = 6")
    (tmp_path / "e.toml").write_text(text)
    run = tol("evolve", "e.toml", "--db", "e.db", "--quiet", cwd=tmp_path)
    assert run.code == 0, run.err
    with sqlite3.connect(tmp_path / "e.db") as con:
        children = con.execute("SELECT i.id, i.initial, i.parent2_id FROM individuals i "
                               "WHERE i.born = 1").fetchall()
        for ind, initial, second in children:
            points = np.array(json.loads(initial))
            expected = (1 if mode == "both" else 0) + 2 * (2 if second else 1)
            assert points.shape[0] == expected and len(np.unique(points, axis=0)) == expected
            first = con.execute('SELECT t.params FROM trials t JOIN learning_runs r ON '
                                'r.id = t.run_id WHERE r.individual_id = ? ORDER BY '
                                't."index" LIMIT ?', (ind, expected)).fetchall()
            # the learner (the BEA's BO design) evaluates the inherited points first
            np.testing.assert_allclose([json.loads(p) for (p,) in first], points)


def test_an_unknown_inheritance_is_refused(tmp_path):
    (tmp_path / "e.toml").write_text(one_generation("x", 1).replace(
        "[learning]", '[reproduction]\ninherit = "genes"\n[learning]'))
    assert_refused(tol("evolve", "e.toml", "--db", "x.db", cwd=tmp_path),
                   "reproduction.inherit", "'samples'")
