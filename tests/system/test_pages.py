"""Every command of the tutorials and how-tos, run as a newcomer would: page after page in
the site's order, in one empty folder outside the repository, shrunk by the ``TOL_SET``
the first tutorial gives. Code blocks with a file name as their title are saved under that
name first (as the page asks); a block titled ``output`` is what the page says the
commands before it print, checked line by line with the numbers left open (the shrunk
run's numbers are its own). A failure names the page and the block's line."""

from __future__ import annotations

import itertools
import re
import shlex
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml

from tests.cli import POSTGRES_URL, ROOT, SERVERS, empty_postgres, tol

DOCS = ROOT / "docs"

# Lines the test does not run, with why: what installs tol is what CI itself runs before
# the tests (tests/system/test_package.py checks the commands agree), and a Jupyter front
# end is interactive (tests/system/test_notebooks.py executes the notebooks).
NOT_RUN = {"git clone": "the checkout CI runs in", "python -m pip install": "CI's install",
           "pip install": "CI's install", "jupyter lab": "interactive; the notebooks are "
           "executed by test_notebooks"}
PLACEHOLDER_DB = "postgresql+psycopg2://USER:PASSWORD@HOST/DATABASE"
OUTPUT_FLAGS = ("-o", "--plot", "--html")  # a file the command is asked to write


@dataclass(frozen=True)
class Block:
    page: str
    line: int  # of the opening fence, 1-based
    lang: str
    title: str
    text: str

    def where(self) -> str:
        return f"{self.page}, the block at line {self.line}"


def pages() -> list[str]:
    """The tutorials and how-tos in the order the site's navigation gives them."""
    nav = yaml.safe_load((ROOT / "mkdocs.yml").read_text())["nav"]
    out: list[str] = []

    def walk(items):
        for item in items:
            for value in (item.values() if isinstance(item, dict) else [item]):
                if isinstance(value, list):
                    walk(value)
                elif value.startswith(("tutorials/", "how-to/")):
                    out.append(value)

    walk(nav)
    return out


FENCE = re.compile(r'^```(\w*)(?:\s+title="([^"]*)")?\s*$')
SNIPPET = re.compile(r'^--8<-- "([^"]+)"$')


def blocks(page: str) -> list[Block]:
    """The page's fenced blocks, with included files in place (as the site shows them)."""
    out, lines = [], (DOCS / page).read_text().splitlines()
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m or not m.group(1):
            i += 1
            continue
        start, body = i, []
        i += 1
        while lines[i] != "```":
            inc = SNIPPET.match(lines[i])
            body.extend((ROOT / inc.group(1)).read_text().splitlines() if inc else [lines[i]])
            i += 1
        out.append(Block(page, start + 1, m.group(1), m.group(2) or "", "\n".join(body)))
        i += 1
    return out


def shrink() -> str:
    """The ``TOL_SET`` the first tutorial gives for trying every page."""
    found = [b for b in blocks("tutorials/first-experiment.md") if b.title == "shrink"]
    assert len(found) == 1, "the first tutorial gives one shrink block"
    value = shlex.split(found[0].text.removeprefix("export "))[0]
    return value.removeprefix("TOL_SET=")


def shape(line: str) -> str:
    """A line with its numbers left open and its spacing made plain."""
    return " ".join(re.sub(r"[-+]?\d+(\.\d+)?", "#", line).split())


@pytest.mark.slow
@pytest.mark.xdist_group(SERVERS)  # its PostgreSQL how-to uses the tests' database
def test_every_command_of_every_tutorial_and_how_to_works(tmp_path, monkeypatch):
    monkeypatch.setenv("TOL_SET", shrink())
    for name in ("DISPLAY", "WAYLAND_DISPLAY"):
        monkeypatch.delenv(name, raising=False)  # the pages say what happens without one
    pg = POSTGRES_URL
    used, ran, printed = set(), [], ""
    for page in pages():
        for block in blocks(page):
            if block.title == "output":
                missing = [line for line in block.text.splitlines() if line.strip() != "..."
                           and shape(line) not in {shape(o) for o in printed.splitlines()}]
                assert not missing, (f"{block.where()}: the commands before it did not "
                                     f"print {missing[0]!r}; they printed:\n{printed}")
            elif block.title and block.title != "shrink":
                (tmp_path / block.title).write_text(block.text + "\n")
            elif block.lang == "bash":
                printed = ""
                for line in block.text.splitlines():
                    words = shlex.split(line.replace(PLACEHOLDER_DB, pg or PLACEHOLDER_DB),
                                        comments=True)
                    skip = next((k for k in NOT_RUN if line.startswith(k)), None)
                    if not words or skip:
                        used.add(skip)
                        continue
                    assert words[0] == "tol", f"{block.where()}: cannot run {line!r}"
                    if PLACEHOLDER_DB in line:
                        if not pg:
                            continue  # no server here (CI always has one: conftest)
                        empty_postgres(pg)
                    run = tol(*words[1:], cwd=tmp_path)
                    assert run.code == 0, (f"{block.where()}: {line!r} failed ({run.code}):"
                                           f"\n{run.err[-2000:]}")
                    for flag, value in itertools.pairwise(words):
                        if flag in OUTPUT_FLAGS:
                            assert (tmp_path / value).exists(), \
                                f"{block.where()}: {line!r} wrote no {value}"
                    printed += run.out + run.err
                    ran.append(f"{page}: {line}")
    assert used - {None} == set(NOT_RUN), "every line the test passes over is on a page"
    assert len(ran) >= 20, ran
    assert not any(Path(ROOT, p).exists() for p in ("report", "tables", "crawler.json")), \
        "nothing was written into the repository"
