"""Shared fixtures: the seed genomes and the paths tests need."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from tests.cli import POSTGRES_URL
from tol.genome.names import SEED_ROBOTS

os.environ.setdefault("MUJOCO_GL", "egl")

ROOT = Path(__file__).resolve().parents[1]
SEED_YAML = ROOT / "tests" / "data" / "revolve"  # the paper's robots, as Revolve wrote them
GENOMES = ROOT / "genomes"
SEEDS = SEED_ROBOTS  # the paper's robots, as tol ships them


@pytest.fixture(scope="session")
def seed_genomes():
    from tol.genome.io import load_genome

    return {name: load_genome(GENOMES / f"{name}.json") for name in SEEDS}


@pytest.fixture(scope="session")
def seed_bodies(seed_genomes):
    from tol.body import build_body

    return {name: build_body(g) for name, g in seed_genomes.items()}


def pytest_configure(config: pytest.Config) -> None:
    """CI runs every PostgreSQL test: a server that is missing there is an error, not a skip."""
    if os.environ.get("CI") and not POSTGRES_URL:
        raise pytest.UsageError("CI runs the PostgreSQL tests: TOL_TEST_POSTGRES_URL is not set "
                                "(.ci/run starts a server and sets it)")


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--release", action="store_true",
                     help="also run the tests marked release (the main job, about ten "
                          "minutes): once before every release, as CONTRIBUTING.md says")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """The tests of the PostgreSQL database share it: one xdist group, run one after
    another (with those marked so by hand, which start Ray). The release tests run only
    when asked for (``--release``): left out of the run, not skipped, so that the suite's
    count says what ran."""
    from tests.cli import SERVERS

    for item in items:
        if "postgres" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.xdist_group(SERVERS))
    if config.getoption("--release"):
        return
    kept = [i for i in items if i.get_closest_marker("release") is None]
    if len(kept) != len(items):
        config.hook.pytest_deselected(items=[i for i in items if i not in kept])
        items[:] = kept


@pytest.fixture()
def postgres() -> str:
    """The URL of the tests' PostgreSQL database, every table dropped: each test starts
    from nothing. Skipped where no server is at hand (CI always has one: see above)."""
    from tests.cli import empty_postgres

    if not POSTGRES_URL:
        pytest.skip("no PostgreSQL server (TOL_TEST_POSTGRES_URL)")
    return empty_postgres(POSTGRES_URL)


@pytest.fixture()
def tmpfs(tmp_path):
    """A small file system of the test's own (8 MB), unmounted afterwards: a disk that
    fills, a medium made read-only (tests marked ``faults.AS_ROOT``)."""
    from tests import faults

    with faults.tmpfs(tmp_path, "8m") as mnt:
        yield mnt
