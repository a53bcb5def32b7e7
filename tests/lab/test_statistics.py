"""The statistics every comparison and study table reports: rank tests, A12 with its
interval, Holm's correction, runs that coincide, and the seeds a decision needs."""

from __future__ import annotations

import pytest

from tests.cli import tol
from tol.lab.analysis.statistics import a12, coinciding, holm, markdown, pairwise, seeds_needed


def test_holm_corrects_step_down_and_keeps_the_order():
    assert holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    assert holm([0.5]) == [0.5] and holm([0.9, 0.8]) == [1.0, 1.0]


def test_pairwise_gives_n_intervals_holm_and_flags_runs_that_coincide():
    arms = {"bea": [3.1, 2.8, 3.4, 3.4, 2.9], "bo": [3.5, 4.4, 3.2, 3.0, 4.1],
            "ea": [1.0, 1.2, 0.9, 1.1, 1.3]}
    rows = pairwise(arms)
    assert [(r["a"], r["b"]) for r in rows] == [("bea", "bo"), ("bea", "ea"), ("bo", "ea")]
    for r in rows:
        assert r["a12_low"] <= r["a12"] <= r["a12_high"]
        assert r["p_holm"] >= r["p_mannwhitney"]
    assert rows[0]["coinciding_a"] == 2 and rows[0]["coinciding_b"] == 0
    assert coinciding([1.0, 1.0, 1.0, 2.0]) == 3
    assert rows[1]["a12"] == a12(arms["bea"], arms["ea"]) == 1.0
    table = "\n".join(markdown(rows, "x"))
    assert "| n A | n B |" in table and "| 5 (2*) | 5 |" in table and "Holm p" in table
    assert "they coincide" in table
    assert pairwise(arms) == rows  # the interval's resampling is seeded: the same table


def test_the_seeds_a_decision_needs_fall_as_the_effect_grows():
    large, medium, huge = (seeds_needed(e) for e in (0.71, 0.64, 0.9))
    assert huge < large < medium
    assert 20 <= large <= 35  # about 27 per arm for d = 0.8 by the t test's rule of thumb
    assert seeds_needed(0.51, most=20) is None  # a tiny effect: beyond the limit asked
    with pytest.raises(ValueError, match=r"in \(0.5, 1\]"):
        seeds_needed(0.5)


@pytest.mark.slow
def test_power_is_asked_of_compare_and_study_and_bad_effects_are_one_line(tmp_path):
    for command in ("compare", "study"):
        told = tol(command, "anything.toml", "--power", "0.9", cwd=tmp_path)
        assert told.code == 0 and "needs 7 seeds per arm" in told.out, told.err
        for bad in ("0.5", "1.2", "big"):
            refused = tol(command, "anything.toml", "--power", bad, cwd=tmp_path)
            assert refused.code == 2 and len(refused.err.strip().splitlines()) == 1
            assert "--power" in refused.err
