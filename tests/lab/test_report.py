"""`tol report`: a static page that a real browser (headless Chromium) loads whole."""

from __future__ import annotations

import json
import re
import shutil
import subprocess

import cv2
import pytest

from tests.browser import page_check
from tests.cli import assert_refused, one_generation, tol

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
# One worker for the module, so that its report is written once, not once per worker.
pytestmark = pytest.mark.xdist_group("report")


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


# The test's own look at a report in Chromium, added to a copy of the page beside it: each
# picture and the video's first frame drawn into a canvas, and the spread of their pixels.
LOOK = """<pre id="drawn"></pre><script>
window.addEventListener("load", async () => {
  const spread = el => {
    const w = el.naturalWidth || el.videoWidth, h = el.naturalHeight || el.videoHeight;
    if (!w || !h) return 0;
    const c = document.createElement("canvas"); c.width = w; c.height = h;
    const ctx = c.getContext("2d"); ctx.drawImage(el, 0, 0);
    const d = ctx.getImageData(0, 0, w, h).data; let s = 0, s2 = 0, n = d.length / 4;
    for (let i = 0; i < d.length; i += 4) { const y = (d[i] + d[i + 1] + d[i + 2]) / 3;
                                            s += y; s2 += y * y; }
    return Math.sqrt(Math.max(0, s2 / n - (s / n) ** 2));
  };
  const out = {};
  for (const img of document.images) out[img.getAttribute("src")] = spread(img);
  const video = document.querySelector("video");
  if (video) {
    if (!video.error && video.readyState < 2) await new Promise(r => {
      video.addEventListener("loadeddata", r); video.addEventListener("error", r); });
    out[video.getAttribute("src")] = video.error ? 0 : spread(video);
  }
  document.getElementById("drawn").textContent = JSON.stringify(out);
});
</script>"""


def drawn(page, tmp_path) -> dict[str, float]:
    """Each picture of the page (and the video's first frame) as Chromium drew it: the
    spread of its pixels' brightness, 0 for one that did not load."""
    look = page.with_name("look.html")
    look.write_text(page.read_text().replace("</body>", LOOK + "</body>"))
    dom = subprocess.run([*browser(tmp_path), "--allow-file-access-from-files", "--dump-dom",
                          look.as_uri()], capture_output=True, text=True, timeout=120).stdout
    look.unlink()
    found = re.search(r'<pre id="drawn">([^<]*)</pre>', dom)
    assert found and found.group(1), dom[-2000:]
    return json.loads(found.group(1))


@pytest.mark.skipif(CHROMIUM is None, reason="no chromium (.ci/run installs it)")
@pytest.mark.slow
def test_a_browser_loads_every_picture_and_the_video(report, tmp_path):
    out, _ = report
    seen = drawn(out / "index.html", tmp_path)
    # 5 figures per generation, 3 bodies, the ancestry, the learning curve and the video
    assert len(seen) == 11 and "gait.webm" in seen, seen
    assert all(v > 5 for v in seen.values()), seen  # each drawn, none blank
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
    seen = drawn(tmp_path / "plain" / "index.html", tmp_path)
    # 5 figures per generation, 2 bodies, the ancestry and the learning curve
    assert len(seen) == 9 and all(v > 5 for v in seen.values()), seen
    (view,) = sorted((tmp_path / "plain" / "best").glob("*.view.html"))[:1]
    check = page_check(view, tmp_path)
    assert check["errors"] == [] and check["std"] > 5


@pytest.mark.skipif(CHROMIUM is None, reason="no chromium (.ci/run installs it)")
@pytest.mark.slow
def test_the_look_sees_a_picture_or_video_that_does_not_load(report, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(report[0], copy)
    (copy / "ancestry.png").unlink()
    (copy / "gait.webm").write_bytes(b"not a video")
    seen = drawn(copy / "index.html", tmp_path)
    assert {k for k, v in seen.items() if v == 0} == {"ancestry.png", "gait.webm"}, seen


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


@pytest.mark.slow
def test_the_best_bodies_are_each_body_once_with_its_clones_counted(report):
    import numpy as np

    from tol.db import open_database
    from tol.genome.io import genome_from_dict, genome_hash
    from tol.lab.analysis.queries import TRAITS, best, body_traits, trait_bands

    db = open_database(report[0].parent / "r.db", create=False)
    every = best(db, 10**6)
    bodies = best(db, 10**6, distinct=True)
    hashes = [genome_hash(genome_from_dict(r["genome"])) for r in bodies]
    assert len(set(hashes)) == len(bodies) and bodies[0]["key"] == every[0]["key"]
    assert sum(r["clones"] + 1 for r in bodies) == len(every)
    assert [r["key"] for r in best(db, 2, distinct=True)] == [r["key"] for r in bodies[:2]]
    means, bands = body_traits(db, 1), trait_bands(db, 1)
    assert means.keys() == bands.keys()
    for g in means:
        for t in TRAITS:
            lo, hi = bands[g][t]
            assert lo <= hi and np.isfinite([lo, hi]).all(), (g, t)
    page = (report[0] / "index.html").read_text()
    assert "<th>clones</th>" in page and "media-check" not in page


@pytest.mark.slow
def test_the_settings_a_report_gives_make_the_run_again_to_the_digit(report, tmp_path):
    out, _ = report
    assert 'href="settings.toml"' in (out / "index.html").read_text()
    again = tmp_path / "again.db"
    assert tol("evolve", out / "settings.toml", "--db", again, "--quiet").code == 0
    first = tol("db", "summary", out.parent / "r.db", "--json").json()["generations"]
    assert tol("db", "summary", again, "--json").json()["generations"] == first
