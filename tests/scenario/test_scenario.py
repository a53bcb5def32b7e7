"""The three scenarios with learned controllers, in oracle and camera mode."""

from __future__ import annotations

import json
import sqlite3

import cv2
import numpy as np
import pytest

from tests.cli import assert_refused, tol
from tol.body import build_body
from tol.brain.weights import load_weights
from tol.core.errors import InputError
from tol.core.shipped import GENOMES, LEARNED
from tol.genome.io import load_genome
from tol.scenario.config import Settings
from tol.scenario.run import Robot, measure, run_repetition


def robot(name: str) -> Robot:
    return Robot(build_body(load_genome(GENOMES / f"{name}.json")),
                 load_weights(LEARNED / f"{name}.json"))


@pytest.mark.parametrize("side", ["left", "right"])
def test_oracle_fixed_target_is_reached(side):
    settings = Settings("fixed", sensing="oracle", target=side, distance=0.6, duration=40.0)
    rep = run_repetition(settings, [robot("spider9")], 0)
    assert rep.metrics["reached"] and rep.metrics["final_distance"] <= 0.2
    assert rep.times[-1] == pytest.approx(rep.metrics["time_to_reach"], abs=0.1)
    # it turned to the target's side
    assert np.sign(rep.robots[0][-1, 0]) == (-1 if side == "left" else 1)


@pytest.mark.slow
def test_camera_fixed_target_is_seen_and_steered_to():
    rep = run_repetition(Settings("fixed", sensing="camera", target="left", distance=0.6,
                                  duration=6.0), [robot("gecko7")], 0)
    assert rep.metrics["seen_fraction"] > 0.8
    assert rep.metrics["final_distance"] < 0.6  # getting closer


@pytest.mark.slow
def test_camera_double_scenario_runs():
    rep = run_repetition(Settings("double", sensing="camera", duration=4.0),
                         [robot("gecko7"), robot("spider9")], 0)
    assert len(rep.robots) == 2
    m = rep.metrics
    for lead in ("", "follower_"):  # A to the target, B to A: distances that make sense
        assert 0 < m[f"{lead}mean_distance"] <= m[f"{lead}max_distance"] < 5.0
    assert 0.5 < m["follower_seen_fraction"] <= 1.0  # B sees A, a modular robot


def test_moving_target_drives_right_then_left():
    rep = run_repetition(Settings("moving", sensing="oracle", duration=20.0),
                         [robot("gecko7")], 0)
    path = rep.target
    turn = len(path) // 2
    assert path[turn, 0] > path[0, 0] + 0.2  # right first
    assert path[-1, 0] < path[turn, 0] - 0.2  # then left
    assert rep.metrics["max_distance"] < 1.0  # the follower keeps up


def test_measure_follows_the_definitions():
    t = np.linspace(0, 2, 5)
    robot = np.column_stack([np.zeros(5), np.linspace(0, 0.8, 5)])
    target = np.tile([0.0, 1.0], (5, 1))
    m = measure(Settings("fixed"), t, [robot], target, [np.ones(5, dtype=bool)])
    assert m["reached"] and m["time_to_reach"] == pytest.approx(2.0)
    assert m["final_distance"] == pytest.approx(0.2)
    assert m["max_distance"] == pytest.approx(1.0)


@pytest.mark.slow
def test_scenario_command_prints_stores_and_plots(tmp_path):
    db, plot = tmp_path / "s.db", tmp_path / "fig.png"
    run = tol("scenario", "moving", "--robot", "gecko7", "--weights", LEARNED / "gecko7.json",
              "--reps", "2", "--duration", "8", "--db", db, "--plot", plot, "--json")
    assert run.code == 0, run.err
    out = run.json()
    group = out["groups"]["moving"]
    assert len(group["repetitions"]) == 2
    reps, summary = group["repetitions"], group["summary"]
    assert summary["repetitions"] == 2
    assert summary["mean_distance_mean"] == pytest.approx(
        np.mean([r["mean_distance"] for r in reps]))
    assert summary["max_distance"] == max(r["max_distance"] for r in reps)
    assert "2 repetitions to run" in run.err and "moving repetition 1 done: " in run.err
    img = cv2.imread(str(plot))
    assert img is not None and img.shape[0] > 300
    with sqlite3.connect(db) as con:
        rows = con.execute("SELECT scenario, repetition, trajectories FROM scenario_runs"
                           ).fetchall()
    assert [(r[0], r[1]) for r in rows] == [("moving", 0), ("moving", 1)]
    traj = json.loads(rows[0][2])
    assert len(traj["robots"][0]) == len(traj["times"]) == len(traj["target"])


@pytest.mark.slow
def test_scenario_fixed_all_sides_and_video(tmp_path):
    video = tmp_path / "v.mp4"
    run = tol("scenario", "fixed", "--robot", "spider9", "--weights", LEARNED / "spider9.json",
              "--target", "all", "--reps", "1", "--duration", "3", "--db", tmp_path / "s.db",
              "--video", video, "--json")
    assert run.code == 0, run.err
    assert set(run.json()["groups"]) == {"left", "ahead", "right"}
    cap = cv2.VideoCapture(str(video))
    assert cap.read()[0]


@pytest.mark.slow
def test_scenario_refuses_bad_arguments(tmp_path):
    w = LEARNED / "spider9.json"
    db = tmp_path / "s.db"
    assert_refused(tol("scenario", "circus", "--robot", "spider9", "--weights", w, "--db", db),
                   "invalid choice: 'circus'")
    assert_refused(tol("scenario", "fixed", "--robot", "spider9", "--db", db), "--weights")
    assert_refused(tol("scenario", "fixed", "--robot", "spider9", "--weights", w,
                       "--target-angle", "40", "--db", db), "field of view")
    assert_refused(tol("scenario", "fixed", "--robot", "spider9", "--weights",
                       LEARNED / "gecko7.json", "--db", db), "13 weights")
    assert_refused(tol("scenario", "fixed", "--robot", "spider9", "--run", "99",
                       "--db", tmp_path / "none.db"), "does not exist")
    assert_refused(tol("scenario", "fixed", "--robot", "spider9", "--weights", w,
                       "--sensing", "sonar", "--db", db), "sensing")
    assert_refused(tol("scenario", "fixed", "--robot", "spider9", "--weights", w,
                       "--duration", "1e9", "--db", db), "--duration: must be at most 3600")
    for flag, name in (("--plot", "p"), ("--plot", "p.mp4"), ("--video", "v.png")):
        assert_refused(tol("scenario", "fixed", "--robot", "spider9", "--weights", w, flag,
                           tmp_path / name, "--db", db), f"argument {flag}", "must end in")
    assert not db.exists()


def test_a_slow_camera_acts_on_each_frame_one_period_late():
    """A sensor read every 4th controller step (a 5-Hz camera under the 20-Hz CPG): the
    robot acts on nothing for the first period, then on the frame of t = 0, held 4 steps."""
    import mujoco

    from tol.sim.model import add_robot, compile_world, new_world
    from tol.sim.world import add_target
    from tol.trial.closed_loop import OracleSensor, SlowSensor, make_agent, run_closed_loop
    from tol.trial.config import TrialConfig

    ctrl, cfg = robot("gecko7"), TrialConfig(duration=1.0)
    spec = new_world(cfg.physics)
    add_robot(spec, ctrl.body)
    add_target(spec, xy=(0.4, 1.0))
    sim = compile_world(spec, [("", ctrl.body)])
    target = mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_BODY, "target")

    def run(sensor):
        agent = make_agent(sim.robot, ctrl.body, ctrl.weights, cfg, sensor)
        return run_closed_loop(sim, [agent], cfg.steps_per_control, cfg.control_hz)

    fast = run(OracleSensor(target, fov_limited=False))  # a reading at every step
    slow = run(SlowSensor(OracleSensor(target, fov_limited=False), 4))
    assert fast.seen[0][1] and not slow.seen[0][1:5].any()
    assert slow.alpha[0][5] == fast.alpha[0][1] and slow.alpha[0][1] != fast.alpha[0][1]
    assert len(set(slow.alpha[0][5:9])) == 1 and slow.alpha[0][9] != slow.alpha[0][5]


def test_the_open_loop_baseline_never_steers():
    rep = run_repetition(Settings("moving", sensing="none", duration=3.0),
                         [robot("gecko7")], 0)
    assert rep.metrics["seen_fraction"] == 0.0
    with pytest.raises(InputError, match="does not divide"):
        run_repetition(Settings("moving", sensing="oracle", camera_hz=7.0, duration=1.0),
                       [robot("gecko7")], 0)
