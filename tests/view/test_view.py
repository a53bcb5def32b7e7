"""`tol view`: the 3-D replay page, drawn by a real browser (headless Chromium, WebGL in
software), and MuJoCo's own viewer in a real X server (Xvfb)."""

from __future__ import annotations

import json
import os
import shutil
import signal
import struct
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

from tests.browser import CHROMIUM, page_check, payload
from tests.cli import assert_refused, tol, tol_started

XVFB = shutil.which("Xvfb")
XWD = shutil.which("xwd")


@pytest.mark.slow
def test_a_page_replays_the_scored_trial_of_a_replay_file(tmp_path):
    learned = tol("learn", "gecko7", "--budget", "6", "--duration", "4", "-o", "g.json",
                  "--quiet", cwd=tmp_path)
    assert learned.code == 0, learned.err
    stored = json.loads((tmp_path / "g.json").read_text())["fitness"]
    run = tol("view", "g.json", "--html", "g.html", cwd=tmp_path)
    assert run.code == 0, run.err
    assert run.out.strip() == (f"wrote g.html: gecko7, fitness {stored:.4f} (stored "
                               f"{stored:.4f}); open it in a browser")
    data = payload(tmp_path / "g.html")
    assert data["replayed"] == data["stored"] == stored  # the very trial that scored
    # one frame every 13 steps of 0.0025 s: 30.8 frames a second over the 4-s trial
    assert (data["stride"], data["frames"]) == (13, 4 * 400 // 13 + 1)
    assert data["fps"] == pytest.approx(1 / (13 * 0.0025))
    assert data["running"][-1] == [pytest.approx(4.0), pytest.approx(stored)]
    assert data["command"] == "tol view g.json --html g.html"


@pytest.mark.slow
@pytest.mark.skipif(CHROMIUM is None, reason="no chromium (.ci/run installs it)")
def test_a_browser_draws_the_page_moving_with_a_mesh_per_geom(tmp_path, seed_bodies):
    run = tol("view", "spider9", "--seed", "3", "--duration", "6", "--html", "s.html",
              cwd=tmp_path)
    assert run.code == 0, run.err
    check = page_check(tmp_path / "s.html", tmp_path)
    assert check["errors"] == []
    assert check["std"] > 5  # a drawn robot on a floor, not a blank canvas
    assert check["differ"] > 0.001  # the middle of the trial is not its start
    # every box of the body and the floor: the model's visible geoms, each one mesh
    assert check["meshes"] == check["drawn"] == len(seed_bodies["spider9"].boxes) + 1
    assert check["frames"] == payload(tmp_path / "s.html")["frames"]


@pytest.mark.slow
@pytest.mark.skipif(CHROMIUM is None, reason="no chromium (.ci/run installs it)")
def test_a_terrain_is_drawn_as_its_height_field(tmp_path):
    run = tol("view", "gecko7", "--duration", "3", "--set", "world.terrain=hills",
              "--html", "h.html", cwd=tmp_path)
    assert run.code == 0, run.err
    data = payload(tmp_path / "h.html")
    (field,) = [g for g in data["geoms"] if g["type"] == "hfield"]
    heights = np.frombuffer(__import__("base64").b64decode(field["heights"]["b64"]),
                            dtype="<f4")
    assert heights.size == field["rows"] * field["cols"] and np.ptp(heights) > 0
    check = page_check(tmp_path / "h.html", tmp_path)
    assert check["errors"] == [] and check["std"] > 5


@pytest.mark.slow
def test_pages_of_the_seed_robots_hold_a_minute_at_30_frames_in_2_mb(seed_bodies, tmp_path):
    from tol.brain.brains import resolve_brain
    from tol.learn.config import RunConfig
    from tol.view.page import trial_settings, write_page
    from tol.view.record import record_trial

    for name, body in seed_bodies.items():
        params = np.random.default_rng(0).random(resolve_brain("cpg").n_params(body))
        rec = record_trial(body, params, RunConfig())
        path = write_page(tmp_path / f"{name}.html", rec, trial_settings(RunConfig()))
        assert rec.frames == 60 * 400 // 13 + 1
        assert path.stat().st_size <= 2 * 10**6, (name, path.stat().st_size)


@pytest.mark.slow
def test_a_stored_run_and_an_individual_are_watched_from_their_database(tmp_path):
    from tests.cli import one_generation

    assert tol("learn", "spider9", "--budget", "6", "--duration", "3", "--db", "l.db",
               "--quiet", cwd=tmp_path).code == 0
    run = tol("view", "l.db", "--run", "1", "--html", "r.html", cwd=tmp_path)
    assert run.code == 0, run.err
    data = payload(tmp_path / "r.html")
    assert data["replayed"] == data["stored"] is not None
    (tmp_path / "e.toml").write_text(one_generation("e", 3))
    assert tol("evolve", "e.toml", "--db", "e.db", "--quiet", cwd=tmp_path).code == 0
    run = tol("view", "e.db", "--individual", "g0-i0", "--html", "i.html", cwd=tmp_path)
    assert run.code == 0, run.err
    assert run.out.startswith("wrote i.html: g0-i0, fitness ")
    best = tol("db", "best", "e.db", "-n", "1", "--view", "--export", "b", cwd=tmp_path)
    assert best.code == 0, best.err
    (page,) = (tmp_path / "b").glob("*.view.html")
    assert f"3-D replay: {Path('b') / page.name}" in best.out
    assert payload(page)["replayed"] == payload(page)["stored"]


@pytest.mark.slow
def test_a_scenario_is_watched_with_its_target_and_second_robot(tmp_path, seed_bodies):
    run = tol("scenario", "double", "--robot", "gecko7", "--weights", "gecko7", "--reps", "1",
              "--duration", "4", "--db", "s.db", "--view", "d.html", cwd=tmp_path)
    assert run.code == 0, run.err
    assert run.out.strip().endswith("wrote d.html: the first repetition in 3-D; open it in "
                                    "a browser")
    data = payload(tmp_path / "d.html")
    assert data["frames"] == 4 * 20 + 1 and data["fps"] == 20  # the controller's rate
    types = [g["type"] for g in data["geoms"]]
    # robot A's and robot B's boxes, the floor and the target (a cylinder that moves)
    assert types.count("box") == 2 * len(seed_bodies["gecko7"].boxes)
    assert types.count("cylinder") == 1 and types.count("plane") == 1
    target = next(g for g in data["geoms"] if g["type"] == "cylinder")
    assert target["body"] >= 0  # drawn where the scenario moves it, frame by frame
    assert data["replayed"] is None and data["running"] == [] and data["target_angle"] is None


def test_without_a_display_the_page_is_written_and_said_so(tmp_path, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    run = tol("view", "gecko7", "--duration", "2", cwd=tmp_path)
    assert run.code == 0, run.err
    assert run.out.startswith("no display here, so wrote gecko7.view.html: gecko7, fitness")
    assert (tmp_path / "gecko7.view.html").is_file()


@pytest.mark.slow
def test_bad_input_is_one_line_and_writes_nothing(tmp_path, monkeypatch):
    (tmp_path / "folder.html").mkdir()
    (tmp_path / "not.json").write_text('{"weights": "no"}')
    assert_refused(tol("view", "gecko7", "--html", "folder.html", cwd=tmp_path),
                   "folder.html")
    assert_refused(tol("view", "gecko7", "--fps", "0", "--html", "a.html", cwd=tmp_path),
                   "--fps")
    assert_refused(tol("view", "not.json", "--html", "b.html", cwd=tmp_path), "not.json")
    assert_refused(tol("view", "none.db", "--run", "1", "--html", "c.html", cwd=tmp_path),
                   "none.db")
    assert_refused(tol("view", "gecko7", "--html", "d.txt", cwd=tmp_path), ".html")
    from tol.view import page

    monkeypatch.setattr(page, "MAX_PAGE_BYTES", 1_200_000)  # what a minute takes
    assert_refused(tol("view", "gecko7", "--html", "e.html", cwd=tmp_path),
                   "more than the", "--fps ")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["folder.html", "not.json"]


def _screenshot(display: str) -> np.ndarray:
    """The X server's screen as an (h, w, 3) array, from ``xwd``'s dump (ZPixmap)."""
    raw = subprocess.run([XWD, "-root", "-silent", "-display", display], capture_output=True,
                         timeout=30, check=True).stdout
    header = struct.unpack(">25I", raw[:100])
    size, width, height, per_line, colours = header[0], header[4], header[5], header[12], \
        header[19]
    start = size + colours * 12
    pixels = np.frombuffer(raw[start: start + per_line * height], dtype=np.uint8)
    return pixels.reshape(height, per_line)[:, : width * 4].reshape(height, width, 4)[..., :3]


@pytest.mark.slow
@pytest.mark.skipif(XVFB is None or XWD is None,
                    reason="no Xvfb or xwd (.ci/run installs xvfb and x11-apps)")
def test_the_native_viewer_shows_the_trial_under_a_display(tmp_path):
    read, write = os.pipe()
    server = subprocess.Popen([XVFB, "-displayfd", str(write), "-screen", "0", "800x600x24",
                               "-nolisten", "tcp"], pass_fds=(write,),
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(write)
    viewer = None
    try:
        display = ":" + os.read(read, 16).decode().strip()
        viewer = tol_started("view", "spider9", "--seed", "2", "--duration", "20",
                             cwd=tmp_path, pipes=True,
                             env={"DISPLAY": display, "MUJOCO_GL": "egl"})
        shot, deadline = None, time.monotonic() + 90
        while time.monotonic() < deadline and viewer.poll() is None:
            time.sleep(1)
            shot = _screenshot(display)
            if shot.std() > 20:  # the window is up and drawn
                break
        assert viewer.poll() is None, viewer.communicate()[1]
        assert shot is not None and shot.std() > 20
        assert not list(tmp_path.iterdir())  # a display: the viewer, no page written
        # A stop while it draws ends it as any command: not a hang, not a segfault (both
        # came about half the time while its window's thread outlived the command)
        viewer.send_signal(signal.SIGTERM)
        _, err = viewer.communicate(timeout=30)
        assert viewer.returncode == 130 and err.strip() == "tol: interrupted", \
            (viewer.returncode, err)
    finally:
        if viewer is not None and viewer.poll() is None:
            viewer.kill()  # a test that failed: end it at once
            viewer.wait(timeout=30)
        server.terminate()
        server.wait(timeout=30)
        os.close(read)
    assert viewer.returncode is not None  # a stop ends it: no process outlives the test
