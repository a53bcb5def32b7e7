"""``tol simulate``, ``tol render`` and ``tol bench`` from the command line."""

from __future__ import annotations

import json
import re

import cv2
import numpy as np
import pytest

from tests.cli import assert_refused, tol

GECKO = "genomes/gecko7.json"  # a genome given as a file


def test_simulate_json_has_the_fitness_and_its_parts():
    run = tol("simulate", GECKO, "--seed", "1", "--duration", "5", "--json")
    assert run.code == 0, run.err
    out = run.json()
    for key in ("fitness", "displacement", "delta", "path_length", "final_position",
                "sim_seconds", "wall_seconds"):
        assert key in out
    assert out["sim_seconds"] == pytest.approx(5.0)
    again = tol("simulate", GECKO, "--seed", "1", "--duration", "5", "--json")
    assert again.json()["fitness"] == out["fitness"]  # deterministic


def test_simulate_with_a_weights_file_and_a_target_angle(tmp_path):
    w = tmp_path / "w.json"
    w.write_text(json.dumps({"weights": [0.5] * 16, "note": "hand-made"}))
    run = tol("simulate", "babyA", "--weights", w, "--duration", "3", "--target-angle", "90",
              "--json")
    assert run.code == 0, run.err
    assert run.json()["weights"] == [0.5] * 16


@pytest.mark.slow
def test_simulate_refuses_bad_input(tmp_path):
    w = tmp_path / "w.json"
    w.write_text(json.dumps({"weights": [0.5] * 3}))
    assert_refused(tol("simulate", "babyA", "--weights", w), "3 weights", "16")
    w.write_text(json.dumps({"weights": [1.5] * 16}))
    assert_refused(tol("simulate", "babyA", "--weights", w), "unit cube")
    w.write_text('{"weights": [NaN, 0.5]}')
    assert_refused(tol("simulate", "babyA", "--weights", w), "NaN")
    w.write_text('{"weights": [1' + "0" * 400 + ', 0.5]}')  # an int no float can hold
    assert_refused(tol("simulate", "babyA", "--weights", w), "numbers from 0 to 1")
    w.write_text("[" * 100_000 + "]" * 100_000)
    assert_refused(tol("simulate", "babyA", "--weights", w), "not a JSON weights file")
    assert_refused(tol("simulate", "babyA", "--duration", "-5"), "--duration")
    assert_refused(tol("simulate", "babyA", "--duration", "nan"), "--duration")
    assert_refused(tol("simulate", "babyA", "--weights", tmp_path / "none.json"), "no such")
    assert_refused(tol("simulate", "nothing-here"), "no such genome")


@pytest.mark.slow
@pytest.mark.parametrize("suffix", [".webm", ".mp4"])
def test_render_writes_a_video(tmp_path, suffix):
    out = tmp_path / f"run{suffix}"
    run = tol("render", "spider9", "--seed", "2", "--duration", "2", "-o", out,
              "--width", "160", "--height", "120")
    assert run.code == 0, run.err
    video = cv2.VideoCapture(str(out))
    frames = 0
    while True:
        ok, frame = video.read()
        if not ok:
            break
        frames += 1
        assert frame.shape == (120, 160, 3)
    assert frames == 40


@pytest.mark.slow
def test_render_draws_a_gait_strip_of_the_video_frames(tmp_path):
    """A .png output is the gait in one picture: frames of the same trial, first and last
    among them, side by side, each as the video shows it."""
    video, strip = tmp_path / "run.mp4", tmp_path / "gait.png"
    args = ("spider9", "--seed", "2", "--duration", "2", "--width", "160", "--height", "120")
    assert tol("render", *args, "-o", video).code == 0
    run = tol("render", *args, "-o", strip, "--frames", "3")
    assert run.code == 0 and "3 frames 1 s apart" in run.out
    picture = cv2.imread(str(strip))
    assert picture.shape == (120, 3 * 160, 3)
    capture = cv2.VideoCapture(str(video))
    frames = [capture.read()[1] for _ in range(40)]
    first, last = picture[:, :160].astype(float), picture[:, 320:].astype(float)
    # the strip is lossless and the video lossy: each third is nearest its own frame
    assert np.abs(first - frames[0]).mean() < np.abs(first - frames[39]).mean()
    assert np.abs(last - frames[39]).mean() < np.abs(last - frames[0]).mean()
    assert_refused(tol("render", *args, "-o", tmp_path / "none.png", "--frames", "13"),
                   "--frames")
    assert not (tmp_path / "none.png").exists()


def test_render_refuses_bad_input_and_leaves_nothing(tmp_path):
    out = tmp_path / "run.mp4"
    assert_refused(tol("render", "spider9", "--duration", "0", "-o", out), "--duration")
    assert_refused(tol("render", "spider9", "-o", tmp_path / "run.gif"), "must end in .webm")
    assert not out.exists()


@pytest.mark.slow
def test_bench_json():
    run = tol("bench", "gecko7", "--duration", "2", "--reps", "1", "--no-fidelity", "--json")
    assert run.code == 0, run.err
    row = run.json()["robots"]["gecko7"]
    for key in ("trial_seconds", "bare_physics_seconds", "overhead",
                "trials_per_second_1_worker", "trials_per_second_2_workers"):
        assert row[key] > 0 or key == "overhead"


@pytest.mark.slow
def test_bench_ranks_learned_gaits_against_the_reference(tmp_path):
    """Besides random controllers, the gaits a database's learning runs found: five trials
    of each run over its range of fitness, ranked under both physics."""
    db = tmp_path / "l.db"
    for seed in ("1", "2"):
        assert tol("learn", "gecko7", "--budget", "8", "--duration", "1", "--seed", seed,
                   "--db", db, "--quiet").code == 0
    run = tol("bench", "gecko7", "--duration", "1", "--reps", "1", "--learned", db, "--json")
    assert run.code == 0, run.err
    row = run.json()["robots"]["gecko7"]
    learned, random = row["fidelity_learned"], row["fidelity"]
    assert learned["controllers"] == 10 and -1 <= learned["spearman"] <= 1
    assert 0 <= learned["largest_rank_change"] < 10 and "largest_rank_change" in random
    text = tol("bench", "gecko7", "--duration", "1", "--reps", "1", "--learned", db)
    assert "on 10 learned gaits (largest rank change" in text.out
    first = text.err.splitlines()[0]  # before any robot: the work and its time
    assert re.match(r"estimate: about \d+:\d\d for 1 robot: each 1 timed trials, 5 pairs of "
                    r"16 on 1 and 2 workers, 20 random controllers and the learned gaits under "
                    r"both physics \(a reference trial took \d+\.\d times as long\); one 1-s "
                    r"trial took \d\.\d\d s here just now$", first), first
    assert_refused(tol("bench", "gecko7", "--learned", db, "--no-fidelity"), "--learned")
