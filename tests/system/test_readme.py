"""What the front page and the committed results say cannot drift from what tol does."""

from __future__ import annotations

import re

import pytest

from tests.cli import ROOT, tiny_experiment, tol

SHORT = ROOT / "tests" / "data" / "short_summary.txt"


def test_the_readme_shows_the_main_jobs_committed_summary():
    readme = (ROOT / "README.md").read_text()
    block = re.search(r"<!-- summary: (\S+) -->\n```text\n(.*?)```", readme, re.S)
    assert block, "the README's main-job summary is missing"
    assert block.group(2) == (ROOT / block.group(1)).read_text(), \
        f"the README's summary is not {block.group(1)}: paste it in"


def test_the_pages_describe_the_main_job_as_its_file_says():
    """The main job's sizes are its file's: the README and the first tutorial quote what
    tol evolve says before it starts (tol.evolution.experiment.plan), not a retyped copy."""
    from tol.evolution.experiment import load_experiment, plan

    said = plan(load_experiment("quick"))
    for page in ("README.md", "docs/tutorials/first-experiment.md"):
        assert said in " ".join((ROOT / page).read_text().split()), \
            f"{page} does not say what the main job does: {said}"


def test_results_copied_into_plain_pages_are_the_committed_files():
    """CONTRIBUTING.md is not part of the site, so its figures are a copy: of the file."""
    for page in ("CONTRIBUTING.md",):
        text = (ROOT / page).read_text()
        blocks = re.findall(r"<!-- included: (\S+) -->\n(.*?)<!-- end -->", text, re.S)
        assert blocks, f"{page} includes no results file"
        for path, copy in blocks:
            assert copy == (ROOT / path).read_text(), f"{page}'s copy of {path} differs"


def test_the_front_pages_pictures_are_committed_with_what_made_them():
    readme = (ROOT / "README.md").read_text()
    pictures = re.findall(r'(?:src="|\]\()(experiments/results/[^")]+\.png)', readme)
    assert any("gait" in p for p in pictures), "the README shows no gait"
    for picture in pictures:
        assert (ROOT / picture).is_file(), picture
        made = (ROOT / picture).parent / "made.md"
        assert made.is_file() and (ROOT / picture).name in made.read_text(), \
            f"{made.relative_to(ROOT)} does not say how {picture} was made"


@pytest.mark.slow
def test_a_short_run_reproduces_its_committed_summary(tmp_path):
    """A change that moves results shows here: the summary of a small experiment, run now,
    against the one committed (update it on purpose, saying why, when results move). Its
    BO phase runs 6 acquisitions after 3 samples of the hypercube, so a change to BO's
    choosing moves it too: with ``kappa = 0.5`` the committed summary's best 0.012 becomes
    0.005, and the test shows that it notices."""
    short = tiny_experiment("short", 11, budget=12, switch_after=9,
                            extra="[learning.bo]\ninitial_samples = 3\n")
    (tmp_path / "short.toml").write_text(short)
    run = tol("evolve", "short.toml", "--db", "short.db", "--quiet", cwd=tmp_path)
    assert run.code == 0, run.err
    assert run.out == SHORT.read_text()
    (tmp_path / "kappa.toml").write_text(short + "kappa = 0.5\n")
    other = tol("evolve", "kappa.toml", "--db", "kappa.db", "--quiet", cwd=tmp_path)
    assert other.code == 0 and other.out != SHORT.read_text(), other.err


@pytest.mark.release
@pytest.mark.slow
def test_the_main_job_prints_its_committed_summary(tmp_path):
    """The README's summary is the main job's: ``tol evolve quick`` run now, from a clean
    folder, prints exactly the committed ``experiments/results/quick/summary.txt`` (about
    ten minutes on two cores: run before every release with ``--release``)."""
    run = tol("evolve", "quick", "--db", "quick.db", "--quiet", cwd=tmp_path)
    assert run.code == 0, run.err
    assert run.out == (ROOT / "experiments" / "results" / "quick" / "summary.txt").read_text()
