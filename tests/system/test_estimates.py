"""Every long command says before it starts how much work it has and about how long its
trials will take (from one trial timed there and then), and keeps the time left current."""

from __future__ import annotations

import re

import pytest

from tests.cli import tiny_experiment, tol
from tol.core.progress import estimate
from tol.vision.train import load_model

ESTIMATE = re.compile(r"estimate: (at most )?about (\d+):(\d\d) of simulation for (\d+) trials "
                      r"on (\d+) workers? \(one .* took (\d+\.\d\d) s here just now")


def _estimate(err: str) -> re.Match:
    found = ESTIMATE.search(err)
    assert found, err
    return found


@pytest.mark.slow
def test_evolve_learn_compare_and_render_say_their_size_and_time_before_they_start(tmp_path):
    exp = tmp_path / "e.toml"
    exp.write_text(tiny_experiment("e", generations=1, size=3, budget=4))
    run = tol("evolve", exp, "--db", tmp_path / "e.db", "--workers", "1")
    assert run.code == 0, run.err
    lines = run.err.splitlines()
    said = _estimate(run.err)
    first = next(i for i, line in enumerate(lines) if line.startswith("estimate: "))
    assert first < next(i for i, line in enumerate(lines) if line.startswith("generation 0"))
    assert said.group(4) == str((3 + 1 * 3) * 4) and said.group(5) == "1"  # newborns x budget
    assert any(re.search(r"newborns, .* trials/s, about \d+:\d\d left", line) for line in lines)
    run = tol("learn", "gecko7", "--budget", "6", "--duration", "1", "--db", tmp_path / "l.db",
              "-o", tmp_path / "g.weights.json")
    assert run.code == 0, run.err
    assert _estimate(run.err).group(4) == "6"
    assert re.search(r"run 1 6/6 .*, \d+:\d\d so far, about 0:00 left", run.err), run.err
    cmp = tmp_path / "c.toml"
    cmp.write_text('[compare]\nrobots = ["gecko7"]\nlearners = ["bo"]\nseeds = [1, 2]\n'
                   f'db = "{tmp_path / "c.db"}"\noutput = "{tmp_path / "c"}"\n'
                   "[learning]\nbudget = 3\n[learning.trial]\nduration = 1.0\n")
    run = tol("compare", cmp, "--workers", "1")
    assert run.code == 0, run.err
    assert _estimate(run.err).group(1) and _estimate(run.err).group(4) == "6"
    run = tol("render", tmp_path / "g.weights.json", "-o", tmp_path / "g.webm", "--width", "64",
              "--height", "48")
    assert run.code == 0, run.err
    assert re.search(r"filming 1 s 20/20, \d+:\d\d so far, about 0:00 left", run.err), run.err


def test_an_estimate_is_its_trials_at_the_time_measured_over_the_workers():
    assert estimate(600, 0.5, 2, "1-s trial").startswith(
        "about 2:30 of simulation for 600 trials on 2 workers (one 1-s trial took 0.50 s")
    assert "on 1 worker (" in estimate(1, 0.5, 0, "x")  # no worker count: one


@pytest.mark.slow
def test_a_study_says_its_size_and_time_before_it_starts(tmp_path):
    for arm in ("a", "b"):
        (tmp_path / f"{arm}.toml").write_text(tiny_experiment(arm, generations=1, size=3,
                                                              budget=3))
    (tmp_path / "s.toml").write_text(f'[study]\nexperiments = ["a.toml", "b.toml"]\n'
                                     f'seeds = [1]\ndb = "{tmp_path / "s.db"}"\n'
                                     f'output = "{tmp_path / "out"}"\n')
    run = tol("study", tmp_path / "s.toml", "--workers", "1")
    assert run.code == 0, run.err
    said = _estimate(run.err)
    assert said.group(1) == "at most " and said.group(4) == str(2 * (3 + 3) * 3)


@pytest.mark.slow
def test_a_long_scenario_batch_says_its_time_before_it_starts(tmp_path):
    run = tol("scenario", "fixed", "--robot", "gecko7", "--weights", "gecko7", "--target",
              "ahead", "--duration", "12", "--reps", "5", "--sensing", "none", "--db",
              tmp_path / "s.db")
    assert run.code == 0, run.err
    lines = run.err.splitlines()
    found = re.match(r"estimate: about \d+:\d\d for 5 repetitions of 12 s, one after another "
                     r"\((\d+\.\d\d) s each, from repetitions of 1 and 3 s", lines[0])
    assert found and float(found.group(1)) > 0, lines
    short = tol("scenario", "fixed", "--robot", "gecko7", "--weights", "gecko7", "--target",
                "ahead", "--duration", "2", "--reps", "2", "--sensing", "none", "--db",
                tmp_path / "t.db")
    assert "estimate" not in short.err  # a short batch is not timed twice


def test_a_part_that_fails_leaves_the_estimate_to_the_pace():
    """A user's part that raises is the run's to record (one line, the run failed), not the
    estimate's: the estimate says none and the command goes on to meet it."""
    from tol.trial.config import TrialConfig
    from tol.trial.run import trial_estimate

    def broken():
        raise RuntimeError("my brain is not ready")

    assert trial_estimate(broken, TrialConfig(), None, 10, 1, "x") == \
        "none before the first trial (RuntimeError: my brain is not ready)"


@pytest.mark.slow
def test_vision_training_and_evaluation_say_their_scenes_and_time_before_they_start(tmp_path):
    """Timed on scenes of a stream of their own, so the model is the one the seed gives."""
    scene_estimate = (r"estimate: about \d+:\d\d for 4 scenes \((\d\.\d{3}) s each, from 6 "
                      r"just now after one to warm up")
    model = tmp_path / "m.npz"
    run = tol("vision", "train", "--n", "2", "-o", model)
    assert run.code == 0, run.err
    lines = run.err.splitlines()
    assert re.match(scene_estimate + "; fitting the SVMs comes on top\\)$", lines[0]), lines
    assert lines[1].startswith("rendering scenes 1/4 target, 0:00 so far")
    again = tmp_path / "again.npz"
    assert tol("vision", "train", "--n", "2", "-o", again, "--json").code == 0
    a, b = load_model(model).classifiers, load_model(again).classifiers
    assert set(a) == set(b) == {"target", "robot"}
    assert all((a[k].weights == b[k].weights).all() and a[k].bias == b[k].bias for k in a)
    run = tol("vision", "eval", "--n", "2", "--model", model)
    assert run.code == 0, run.err
    assert re.match(scene_estimate + "\\)$", run.err.splitlines()[0]), run.err
    assert "detecting on scenes 4/4 robot" in run.err
