"""The Ray engine on a real two-node Ray cluster started here: the same results as the
local engine, and a killed worker and a lost node survived."""

from __future__ import annotations

import functools
import os
import signal
import sqlite3
import threading
import time

import pytest

from tests import faults
from tests.cli import SERVERS, tol_process
from tests.helpers import experiment_file, final_population, individuals
from tests.ray_cluster import ray_cluster, wait_for_nodes
from tol.core.settings import override
from tol.db.session import open_database
from tol.evolution.experiment import load_experiment
from tol.evolution.loop import evolve
from tol.execution.base import WorkerLost
from tol.execution.local import SerialExecutor

ray = pytest.importorskip("ray", reason="the Ray extra is not installed (pip install '.[ray]')")
pytestmark = pytest.mark.xdist_group(SERVERS)  # one cluster of the module's at a time


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A head and a second node of one CPU each; the driver authenticates with the
    cluster's token."""
    tmp = tmp_path_factory.mktemp("ray")
    with ray_cluster(tmp, cpus=(1, 1)) as c, pytest.MonkeyPatch.context() as mp:
        mp.setenv("RAY_AUTH_TOKEN_PATH", c.env["RAY_AUTH_TOKEN_PATH"])
        mp.setenv("PYTHONPATH", c.env["PYTHONPATH"])
        ray.init(address=c.address, logging_level="WARNING", log_to_driver=False)
        try:
            wait_for_nodes(ray, 2)
        finally:
            ray.shutdown()
        yield c


@pytest.fixture(scope="module")
def local_run(tmp_path_factory):
    """The reference: the same experiment on the local engine."""
    tmp = tmp_path_factory.mktemp("local")
    path = experiment_file(tmp, workers=1, extra="", name="tiny.toml")
    exp = override(load_experiment(path), {"generations": 1, "db": str(tmp / "local.db")})
    evolve(exp, open_database(exp.database), SerialExecutor(), log=lambda m: None)
    return path, tmp / "local.db"


@pytest.mark.slow
def test_evolution_on_ray_gives_what_the_local_engine_gives(cluster, local_run, tmp_path):
    path, local_db = local_run
    db = tmp_path / "ray.db"
    run = tol_process("evolve", path, "--generations", "1", "--db", db, "--executor", "ray",
              "--address", cluster.address, "--workers", "2", "--quiet")
    assert run.code == 0, run.err
    assert individuals(db) == individuals(local_db)
    assert final_population(db) == final_population(local_db)


@pytest.mark.slow
def test_evolution_on_ray_into_postgres(cluster, local_run, postgres):
    path, local_db = local_run
    run = tol_process("evolve", path, "--generations", "1", "--db", postgres,
                      "--executor", "ray", "--address", cluster.address, "--quiet", "--json")
    assert run.code == 0, run.err
    local = tol_process("db", "summary", local_db, "--json").json()["generations"]
    # the same individuals; a mean may differ in its last bit (rows come back in another
    # order from PostgreSQL)
    numbers = [{k: v for k, v in g.items() if k != "world"} for g in local]
    got = run.json()["generations"]
    assert [{k: v for k, v in g.items() if k != "world"} for g in got] == \
        [pytest.approx(g, rel=1e-12) for g in numbers]
    assert [g["world"] for g in got] == [g["world"] for g in local]


@pytest.mark.slow
def test_a_killed_worker_and_a_lost_node_are_survived(cluster, local_run, tmp_path):
    """The first two jobs run one on each node; the test SIGKILLs the head's worker and
    stops the second node while both are mid-job. Both come back as WorkerLost, are run
    again on the head, and the experiment ends as the local one did."""
    from tol.execution.ray_engine import RayExecutor

    path, local_db = local_run
    hold = tmp_path / "hold"
    hold.mkdir()
    _head, second = cluster.nodes
    seen: dict[str, bool] = {}

    def strike() -> None:
        deadline = time.monotonic() + 120
        while len(list(hold.iterdir())) < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
        for marker in list(hold.iterdir())[:2]:
            pid = int(marker.read_text())
            if second.has(pid):
                seen["node"] = True
            else:
                seen["worker"] = True
                os.kill(pid, signal.SIGKILL)
        second.stop()
        (hold / "go").write_text("")

    exp = override(load_experiment(path), {"generations": 1, "db": str(tmp_path / "f.db")})
    lines: list[str] = []
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("RAY_AUTH_TOKEN_PATH", cluster.env["RAY_AUTH_TOKEN_PATH"])
        executor = RayExecutor(workers=2, address=cluster.address)
        killer = threading.Thread(target=strike)
        killer.start()
        try:
            evolve(exp, open_database(exp.database), executor, log=lines.append,
                   learner=functools.partial(faults.hold_then_learn, str(hold)))
        finally:
            killer.join()
            executor.close()
    assert seen == {"node": True, "worker": True}
    retried = [m for m in lines if "retrying" in m]
    assert len(retried) == 2 and all(WorkerLost.__name__ in m for m in retried), lines
    with sqlite3.connect(tmp_path / "f.db") as con:
        keys = [k for (k,) in con.execute("SELECT key FROM individuals")]
    assert len(keys) == len(set(keys)) == 8  # every newborn stored once
    assert individuals(tmp_path / "f.db") == individuals(local_db)
    assert final_population(tmp_path / "f.db") == final_population(local_db)
