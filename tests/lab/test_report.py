"""`tol report`: a static page that a real browser (headless Chromium) loads whole."""

from __future__ import annotations

import re
import shutil
import subprocess

import cv2
import pytest

from tests.browser import page_check
from tests.cli import assert_refused, one_generation, tol

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("report")
    exp = tmp / "r.toml"
    exp.write_text(one_generation("r", seed=2))
    db = tmp / "r.db"
    assert tol("evolve", exp, "--db", db, "--quiet").code == 0
    run = tol("report", db, "-o", tmp / "out", "-n", "3", "--video")
    assert run.code == 0, run.err
    return tmp / "out", run


@pytest.mark.slow
def test_the_report_has_every_part(report):
    out, run = report
    assert run.out.strip() == f"wrote {out / 'index.html'}"
    steps = [line for line in run.err.splitlines() if line.startswith("report ")]
    assert len(steps) == 8 and steps[-1].startswith("report 8/8")  # progress, step by step
    page = (out / "index.html").read_text()
    for part in ("Fitness per generation", "distribution.png", "Made by <code>tol evolve</code>",
                 "delta.png", "traits.png",
                 "mujoco 4.", "Diversity per generation", "The best bodies",
                 "gait.webm", "ancestry.png", "learning.png", "[learning.trial]",
                 "tol simulate best/"):
        assert part in page, part
    assert len(list((out / "bodies").glob("*.png"))) == 3
    assert len(list((out / "best").glob("*.weights.json"))) == 3
    views = sorted((out / "best").glob("*.view.html"))  # each best body in 3-D
    assert len(views) == 3
    for view in views:
        assert f'href="best/{view.name}">watch it in 3-D' in page
    video = cv2.VideoCapture(str(out / "gait.webm"))
    assert video.read()[0] and video.get(cv2.CAP_PROP_FRAME_WIDTH) == 480


def browser(tmp_path) -> list[str]:
    return [CHROMIUM, "--headless=new", "--no-sandbox", "--disable-gpu",
            "--virtual-time-budget=15000", f"--user-data-dir={tmp_path / 'profile'}"]


def media_check(page, tmp_path) -> str:
    """What the page's own check says once Chromium has loaded it."""
    dom = subprocess.run([*browser(tmp_path), "--dump-dom", page.as_uri()],
                         capture_output=True, text=True, timeout=120).stdout
    found = re.search(r'<p id="media-check">([^<]*)</p>', dom)
    assert found, dom[-2000:]
    return found.group(1)


@pytest.mark.skipif(CHROMIUM is None, reason="no chromium (.ci/run installs it)")
@pytest.mark.slow
def test_a_browser_loads_every_picture_and_the_video(report, tmp_path):
    out, _ = report
    # 5 figures per generation, 3 bodies, the ancestry and the learning curve
    assert media_check(out / "index.html", tmp_path) == "all 10 pictures and the video loaded"
    args = browser(tmp_path)
    url = (out / "index.html").as_uri()
    shot = tmp_path / "page.png"
    subprocess.run([*args, f"--screenshot={shot}", "--window-size=1200,2400", url],
                   capture_output=True, timeout=120, check=True)
    image = cv2.imread(str(shot))
    assert image is not None and image.shape[:2] == (2400, 1200)
    assert image.std() > 10  # a page with pictures, not a blank one


@pytest.mark.skipif(CHROMIUM is None, reason="no chromium (.ci/run installs it)")
@pytest.mark.slow
def test_without_video_the_report_is_pictures_and_3d_replays(report, tmp_path):
    db = report[0].parent / "r.db"
    run = tol("report", db, "-o", tmp_path / "plain", "-n", "2")
    assert run.code == 0, run.err
    assert not (tmp_path / "plain" / "gait.webm").exists()
    assert "report 6/6" in run.err.splitlines()[-1]
    # 5 figures per generation, 2 bodies, the ancestry and the learning curve
    assert media_check(tmp_path / "plain" / "index.html", tmp_path) == "all 9 pictures loaded"
    (view,) = sorted((tmp_path / "plain" / "best").glob("*.view.html"))[:1]
    check = page_check(view, tmp_path)
    assert check["errors"] == [] and check["std"] > 5


@pytest.mark.skipif(CHROMIUM is None, reason="no chromium (.ci/run installs it)")
@pytest.mark.slow
def test_the_check_sees_a_picture_or_video_that_does_not_load(report, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(report[0], copy)
    (copy / "ancestry.png").unlink()
    (copy / "gait.webm").write_bytes(b"not a video")
    assert media_check(copy / "index.html", tmp_path) == "failed to load: ancestry, video"


def test_report_refuses_a_missing_database_and_leaves_nothing(tmp_path):
    assert_refused(tol("report", tmp_path / "none.db", "-o", tmp_path / "out"), "does not exist")
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_a_second_report_into_the_same_folder_replaces_the_first(report, tmp_path):
    out, _ = report
    copy = tmp_path / "again"
    shutil.copytree(out, copy)  # a report of three bodies, as tol wrote it
    db = out.parent / "r.db"
    run = tol("report", db, "-o", copy, "-n", "2")
    assert run.code == 0, run.err
    assert len(list((copy / "bodies").glob("*.png"))) == 2  # tol's folder replaced whole
    (copy / "bodies" / "mine.png").write_bytes(b"mine")  # a file of the user's: never lost
    assert_refused(tol("report", db, "-o", copy, "-n", "2"), "bodies/mine.png",
                   "tol did not write")
    assert (copy / "bodies" / "mine.png").read_bytes() == b"mine"


def test_a_report_of_an_experiment_with_nobody_learned_is_one_line(tmp_path):
    db = tmp_path / "empty.db"
    from tol.core.settings import override
    from tol.db.session import open_database
    from tol.evolution.experiment import ExperimentConfig
    from tol.evolution.store import start_experiment

    exp = override(ExperimentConfig(), {"name": "empty", "db": str(db)})
    start_experiment(open_database(str(db)), exp, resume=False)
    assert_refused(tol("report", db, "-o", tmp_path / "out"), "no individual that has learned")
    assert not (tmp_path / "out").exists()
