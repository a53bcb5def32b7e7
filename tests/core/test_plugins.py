"""Learners, tasks, terrains and module kinds as plug-ins, and the record of what ran.

Each plug-in of the user's own is written by the test into a folder of its own (never
inside tol), and found by name from there, as a researcher's would be.
"""

from __future__ import annotations

import json
import sqlite3
import textwrap
import uuid
from pathlib import Path

import numpy as np
import pytest

from tests.cli import assert_refused, tol
from tol.body import build_body
from tol.core.errors import InputError
from tol.core.settings import override
from tol.learn import RunConfig, learn
from tol.learn.base import LEARNERS
from tol.sim.model import build_model
from tol.sim.terrains import TERRAINS
from tol.sim.world import Ground, ground_of
from tol.trial.config import WorldConfig
from tol.trial.evaluate import Evaluator
from tol.trial.registry import TASKS

SMALL = ["--budget", "12", "--duration", "3", "--quiet"]


def module(folder: Path, source: str) -> str:
    """Write a module of the user's into ``folder`` under a fresh name; returns the name."""
    name = f"user_{uuid.uuid4().hex[:8]}"
    (folder / f"{name}.py").write_text(textwrap.dedent(source))
    return name


RANDOM_SEARCH = """
    import numpy as np

    class Search:
        phase = "RS"

        def __init__(self, dim, seed, batch=3, low=0.0):
            self.rng, self.dim, self.batch, self.low = np.random.default_rng(seed), dim, batch, low
            self.best_x, self.best_y = np.full(dim, 0.5), -np.inf

        def ask(self):
            return self.low + (1 - self.low) * self.rng.random((self.batch, self.dim))

        def tell(self, x, y, sim_seconds=None):
            i = int(np.argmax(y))
            if y[i] > self.best_y:
                self.best_x, self.best_y = x[i], float(y[i])

        def best(self):
            return self.best_x, self.best_y

        def record(self):
            return {"batch": self.batch}
"""


def stored(db: Path, sql: str) -> list[tuple]:
    with sqlite3.connect(db) as con:
        return con.execute(sql).fetchall()


# -- the registry ------------------------------------------------------------------------


def test_a_registry_names_its_declared_parts_without_importing_their_code(tmp_path,
                                                                          monkeypatch):
    """A built-in part is declared by name and "module:attr" (with its settings table, if
    it has one): the registry lists, checks and tables it without importing the module,
    which is imported on the first lookup of the part."""
    import sys

    from tol.core.registry import Builtin, Registry
    from tol.core.settings import Node

    module = f"parts_{uuid.uuid4().hex[:8]}"
    (tmp_path / f"{module}.py").write_text("def zeta():\n    return 'zeta'\n\n"
                                           "def alpha():\n    return 'alpha'\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    parts = Registry("part", builtins={"zeta": f"{module}:zeta",
                                       "alpha": Builtin(f"{module}:alpha", Node, "its table")})
    assert parts.names() == ("zeta", "alpha")  # in their declared order
    assert "alpha" in parts and "omega" not in parts and len(parts) == 2
    parts.check("zeta")
    assert parts.tables() == {"alpha": (Node, "its table")}
    assert module not in sys.modules  # nothing above needed the code
    assert parts["zeta"]() == "zeta" and parts.resolve("alpha")[1].to_dict() == {"name": "alpha"}
    assert module in sys.modules
    with pytest.raises(InputError, match="registered twice"):
        parts.register("zeta")(lambda: None)


# -- learners ---------------------------------------------------------------------------


def test_every_list_of_learners_comes_from_the_registry(tmp_path):
    names = LEARNERS.names()
    assert set(names) == {"bea", "bo", "ea", "cmaes"}
    refused = tol("learn", "gecko7", "--db", tmp_path / "x.db", "--learner", "sgd")
    assert_refused(refused, "unknown learner 'sgd'", ", ".join(names), "module:Name")
    assert not (tmp_path / "x.db").exists()
    shown = " ".join(tol("learn", "--help").out.split())
    assert all(f"'{n}'" in shown for n in names)
    from tol.lab.comparison.config import CompareConfig

    assert set(CompareConfig(learners=names).learners) == set(names)


@pytest.mark.slow
def test_cmaes_learns_and_resumes_exactly_like_the_others(tmp_path):
    db = tmp_path / "c.db"
    whole = tol("learn", "gecko7", "--learner", "cmaes", "--seed", "2", "--db", db,
                     "--budget", "30", "--duration", "3", "--quiet", "--json")
    assert whole.code == 0, whole.err
    record = whole.json()["record"]
    assert record["population"] == 4 + int(3 * np.log(13)) and record["generations"] == 2
    # a run cut mid-generation (17 of 30 trials stored) resumes to the same trials
    from tol.db.session import open_database
    from tol.learn.store import continue_run, create_run, load_run

    base = open_database(str(db))
    _, genome, cfg, _ = load_run(base, 1)
    cut = create_run(base, genome, cfg)
    with base.session() as s:
        from tol.db.models import TrialRecord

        rows = s.query(TrialRecord).filter_by(run_id=1).order_by(TrialRecord.index).all()
        s.add_all(TrialRecord(run_id=cut, **{c: getattr(r, c) for c in (
            "index", "phase", "params", "fitness", "displacement", "path_length", "parts",
            "sim_seconds", "wall_sim_seconds", "wall_learner_seconds")}) for r in rows[:17])
        s.commit()
    continue_run(base, cut)
    same = 'SELECT params, fitness FROM trials WHERE run_id = {} ORDER BY "index"'
    assert stored(db, same.format(cut)) == stored(db, same.format(1))
    assert stored(db, f"SELECT record FROM learning_runs WHERE id = {cut}") == \
        stored(db, "SELECT record FROM learning_runs WHERE id = 1")


def test_cmaes_leaves_numpys_global_random_state_alone(seed_bodies):
    run = override(RunConfig(), {"learning.learner": "cmaes", "learning.budget": 8,
                                 "learning.trial.duration": 2.0})
    np.random.seed(11)
    expected = np.random.random()
    np.random.seed(11)
    first = learn(seed_bodies["gecko7"], run).best_fitness
    assert np.random.random() == expected
    np.random.seed(99)  # whatever else the process draws, the run is the same
    assert learn(seed_bodies["gecko7"], run).best_fitness == first


def test_a_learner_of_ones_own_is_built_from_the_options_and_recorded(tmp_path):
    name = module(tmp_path, RANDOM_SEARCH)
    (tmp_path / "run.toml").write_text(f'[learning]\nlearner = "{name}:Search"\n'
                                       "[learning.options]\nbatch = 4\n")
    run = tol("learn", "gecko7", "--config", "run.toml", "--db", "r.db", *SMALL, "--json",
                   cwd=tmp_path)
    assert run.code == 0, run.err
    assert run.json()["record"] == {"batch": 4} and run.json()["learner"] == f"{name}:Search"
    (sources,) = stored(tmp_path / "r.db", "SELECT sources FROM learning_runs")[0]
    learner = json.loads(sources)["learner"]
    digest = __import__("hashlib").sha256((tmp_path / f"{name}.py").read_bytes()).hexdigest()
    assert learner == {"name": f"{name}:Search", "module": name,
                       "file": str((tmp_path / f"{name}.py").resolve()), "sha256": digest,
                       "helpers": []}  # it imports no module of the user's
    phases = {p for (p,) in stored(tmp_path / "r.db", "SELECT phase FROM trials")}
    assert phases == {"RS"}


@pytest.mark.parametrize(("source", "options", "needle"), [
    ("import nowhere_to_be_found\n", "", "does not import (ModuleNotFoundError"),
    ("X = 1\n", "", "has no 'Search'"),
    (RANDOM_SEARCH, "colour = 3\n", "cannot be built as Search(dim, seed, **learning.options)"),
    (RANDOM_SEARCH.replace("self.rng, self.dim", "raise RuntimeError('broken')\n            "
                           "self.rng, self.dim"), "", "failed while being built (RuntimeError"),
    ("class Search:\n    def ask(self): pass\n", "", "has no tell, best method"),
])
def test_a_broken_learner_is_one_line_before_anything_is_stored(tmp_path, source, options,
                                                                   needle):
    name = module(tmp_path, source)
    (tmp_path / "run.toml").write_text(f'[learning]\nlearner = "{name}:Search"\n'
                                       f"[learning.options]\n{options}")
    run = tol("learn", "gecko7", "--config", "run.toml", "--db", "b.db", *SMALL,
                   cwd=tmp_path)
    assert_refused(run, f"learner {name}:Search", needle)
    assert not (tmp_path / "b.db").exists()


def test_points_outside_the_cube_fail_the_run_naming_the_learner(tmp_path):
    name = module(tmp_path, RANDOM_SEARCH)
    (tmp_path / "run.toml").write_text(f'[learning]\nlearner = "{name}:Search"\n'
                                       "[learning.options]\nlow = 1.5\n")
    run = tol("learn", "gecko7", "--config", "run.toml", "--db", "o.db", *SMALL,
                   cwd=tmp_path)
    assert_refused(run, f"learner {name}:Search", "outside the unit cube")
    assert stored(tmp_path / "o.db", "SELECT status FROM learning_runs") == [("failed",)]


@pytest.mark.parametrize(("old", "new", "needle"), [
    ("def ask(self):\n", "def ask(self):\n            raise KeyError('gone')\n",
     "in ask(), failed (KeyError: 'gone')"),
    ("def tell(self, x, y, sim_seconds=None):\n",
     "def tell(self, x, y, sim_seconds=None):\n            import sys; sys.exit(0)\n",
     "in tell(), called sys.exit(0)"),
    ("return self.best_x, self.best_y", "return self.best_x, float('nan')",
     "best() returned fitness nan, not a number"),
    ("return self.best_x, self.best_y", "return self.best_x[:2], self.best_y",
     "best() returned weights of shape (2,)"),
    ("return self.low + (1 - self.low) * self.rng.random((self.batch, self.dim))",
     "return self.rng.random((self.batch, self.dim)) + 3j",
     "ask() returned complex numbers"),
    ('return {"batch": self.batch}', 'return {"rng": self.rng}',
     "record() returned what cannot be stored as JSON"),
])
def test_a_learner_that_misbehaves_while_learning_fails_its_run_in_one_line(tmp_path, old, new,
                                                                            needle):
    assert old in RANDOM_SEARCH
    name = module(tmp_path, RANDOM_SEARCH.replace(old, new))
    run = tol("learn", "gecko7", "--learner", f"{name}:Search", "--db", "m.db", *SMALL,
              cwd=tmp_path)
    assert_refused(run, f"learner {name}:Search", needle)
    assert stored(tmp_path / "m.db", "SELECT status FROM learning_runs") == [("failed",)]


def test_a_learner_that_writes_into_what_it_is_told_cannot_change_the_stored_trials(tmp_path):
    told = "self.best_x, self.best_y = x[i], float(y[i])\n"
    name = module(tmp_path, RANDOM_SEARCH.replace(told, told.replace("x[i]", "x[i].copy()")
                                                  + "            x[:] = 7.0\n"
                                                  "            y[:] = 7.0\n"))
    run = tol("learn", "gecko7", "--learner", f"{name}:Search", "--db", "w.db", *SMALL,
              cwd=tmp_path)
    assert run.code == 0, run.err
    trials = stored(tmp_path / "w.db", "SELECT params, fitness FROM trials")
    assert trials  # the learner's points were stored, each checked below
    for params, fitness in trials:
        assert all(0 <= v <= 1 for v in json.loads(params)) and fitness != 7.0
    ((best,),) = stored(tmp_path / "w.db", "SELECT best_fitness FROM learning_runs")
    assert best != 7.0


def test_a_task_that_changes_the_working_folder_leaves_the_outputs_where_named(tmp_path):
    (tmp_path / "elsewhere").mkdir()
    name = module(tmp_path, f"""
        import os

        def wander(trajectory):
            os.chdir({str(tmp_path / "elsewhere")!r})
            return float(trajectory[-1, 1])
    """)
    run = tol("learn", "gecko7", "--set", f"world.task={name}:wander", "--db", "c.db",
              "-o", "w.json", *SMALL, cwd=tmp_path)
    assert run.code == 0, run.err
    assert (tmp_path / "w.json").exists() and not list((tmp_path / "elsewhere").iterdir())


@pytest.mark.slow
def test_a_learners_changed_or_vanished_code_is_refused_on_resume(tmp_path):
    name = module(tmp_path, RANDOM_SEARCH)
    args = ["learn", "gecko7", "--learner", f"{name}:Search", "--db", "v.db", *SMALL]
    assert tol(*args, cwd=tmp_path).code == 0
    with sqlite3.connect(tmp_path / "v.db") as con:  # as if it had been interrupted
        con.execute("UPDATE learning_runs SET status = 'interrupted'")
        con.execute('DELETE FROM trials WHERE "index" >= 6')
    source = tmp_path / f"{name}.py"
    source.write_text(source.read_text() + "\n# changed\n")
    resume = ["learn", "--resume", "1", "--db", "v.db", "--quiet"]
    assert_refused(tol(*resume, cwd=tmp_path), f"{name}:Search is not the code",
                   "has changed since")
    source.unlink()
    import sys

    sys.modules.pop(name, None)
    assert_refused(tol(*resume, cwd=tmp_path), f"module {name!r} does not import")


# -- tasks ---------------------------------------------------------------------------------


@pytest.mark.slow
def test_distance_is_the_displacement_whatever_the_direction(seed_bodies):
    params = np.random.default_rng(4).random((3, 13))
    directed = Evaluator(seed_bodies["gecko7"], world=WorldConfig()).evaluate(params)
    distance = Evaluator(seed_bodies["gecko7"], world=WorldConfig(task="distance")) \
        .evaluate(params)
    for d, r in zip(directed, distance, strict=True):
        assert r.value == pytest.approx(r.displacement, abs=1e-12)
        assert r.parts() == {} and set(d.parts()) == {"delta", "e1", "e2", "e3"}
        assert np.array_equal(d.xy, r.xy)  # the task changes the score, not the trial
    assert set(TASKS.names()) == {"directed", "distance", "efficient"}


def test_a_task_of_ones_own_gets_the_trajectory_and_its_parts_are_stored(tmp_path):
    name = module(tmp_path, """
        import numpy as np

        def east(trajectory):
            assert trajectory.shape[1] == 3 and not trajectory[0].any()
            return {"fitness": float(trajectory[-1, 0]), "north": float(trajectory[-1, 1])}
    """)
    run = tol("learn", "gecko7", "--set", f"world.task={name}:east", "--db", "t.db",
                   *SMALL, cwd=tmp_path)
    assert run.code == 0, run.err
    rows = stored(tmp_path / "t.db", "SELECT fitness, parts, displacement FROM trials")
    for fitness, parts, displacement in rows:
        assert set(json.loads(parts)) == {"north"} and displacement >= abs(fitness) - 1e-12


@pytest.mark.slow
def test_a_task_that_takes_the_record_sees_every_hinge_and_costs_the_others_nothing(
        tmp_path, seed_bodies):
    name = module(tmp_path, """
        import numpy as np

        def calm(trial):
            n = 6  # gecko7's hinges
            for a in (trial.joints, trial.joint_velocities, trial.targets, trial.forces):
                assert a.shape == (len(trial.times), n) and np.isfinite(a).all()
            assert trial.orientation.shape == (len(trial.times), 4)
            assert np.abs(trial.forces).max() <= 0.17658 + 1e-12  # the servo's effort
            return {"fitness": -float(np.abs(trial.joint_velocities).mean()),
                    "peak_torque": float(np.abs(trial.forces).max())}

        calm.takes_record = True
    """)
    run = tol("learn", "gecko7", "--set", f"world.task={name}:calm", "--db", "c.db", *SMALL,
              cwd=tmp_path)
    assert run.code == 0, run.err
    parts = [json.loads(p) for (p,) in stored(tmp_path / "c.db", "SELECT parts FROM trials")]
    assert parts and all(0 < p["peak_torque"] <= 0.17658 + 1e-12 for p in parts)
    params = np.random.default_rng(1).random((2, 13))
    for world in (WorldConfig(), WorldConfig(task="efficient")):
        results = Evaluator(seed_bodies["gecko7"], world=world).evaluate(params)
        assert all(r.failure is None for r in results)
    for r in results:  # the efficient task: metres per (1 J + the servos' work)
        assert r.score["energy"] > 0
        assert r.value == pytest.approx(r.displacement / (1 + r.score["energy"]), rel=1e-12)


@pytest.mark.slow
def test_a_task_that_takes_the_ground_contacts_sees_each_module_and_changes_no_physics(
        tmp_path, seed_bodies):
    name = module(tmp_path, """
        import numpy as np

        def grounded(trial):
            touching = trial.contacts > 0
            assert trial.contacts.shape == (len(trial.times), len(trial.modules))
            assert trial.ground_forces.shape == (*trial.contacts.shape, 3)
            # the ground pushes only where there is contact, and never pulls down
            assert (trial.ground_forces[~touching] == 0).all()
            assert (trial.ground_forces[..., 2] >= -1e-9).all()
            return {"fitness": float(np.hypot(*trial.position[-1, :2])),
                    "core_on_ground": float(touching[:, 0].mean())}

        grounded.takes_contacts = True
    """)
    run = tol("learn", "gecko7", "--set", f"world.task={name}:grounded", "--db", "g.db",
              *SMALL, cwd=tmp_path)
    assert run.code == 0, run.err
    parts = [json.loads(p) for (p,) in stored(tmp_path / "g.db", "SELECT parts FROM trials")]
    assert parts and all(0 <= p["core_on_ground"] <= 1 for p in parts)

    seen = []

    def weight(trial):
        seen.append(trial)
        return float(np.hypot(*trial.position[-1, :2]))

    weight.takes_contacts = True
    from tol.core.provenance import builtin
    from tol.trial.config import TrialConfig
    from tol.trial.task import Task

    TASKS.register("t_weight")(Task("t_weight", weight, builtin("t_weight"),
                                    takes_contacts=True))
    try:
        params, trial = np.random.default_rng(1).random((2, 13)), TrialConfig(duration=10.0)
        body = seed_bodies["gecko7"]
        plain = Evaluator(body, trial, world=WorldConfig(task="distance")).evaluate(params)
        sensed = Evaluator(body, trial, world=WorldConfig(task="t_weight")).evaluate(params)
    finally:
        TASKS.unregister("t_weight")
    assert [r.value for r in sensed] == [r.value for r in plain]  # sensors change nothing
    mass = sum(box.mass for box in body.boxes)
    for record in seen:
        assert record.modules == tuple(dict.fromkeys(b.module for b in body.boxes))
        assert record.contacts[0].sum() == 0  # it starts just above the floor
        # over 10 s the ground carries the robot's weight on average (its vertical
        # momentum starts and ends near zero); sampled at the control rate, within 15 %
        mean_lift = record.ground_forces[:, :, 2].sum(axis=1).mean()
        assert mean_lift == pytest.approx(mass * 9.81, rel=0.15)


@pytest.mark.parametrize("returned", ["float('nan')", "'fast'", "{'speed': 1.0}", "10**400",
                                      "1e308", "{'fitness': 1.0, 'displacement': 2.0}",
                                      "{'fitness': 1.0, 'genome': 2.0}"])
def test_a_task_without_a_finite_number_fails_the_run_naming_it(tmp_path, returned):
    name = module(tmp_path, f"def bad(trajectory):\n    return {returned}\n")
    run = tol("learn", "gecko7", "--set", f"world.task={name}:bad", "--db", "n.db",
                   *SMALL, cwd=tmp_path)
    assert_refused(run, f"task {name}:bad")
    assert stored(tmp_path / "n.db", "SELECT status FROM learning_runs") == [("failed",)]
    ((failure, fitness),) = stored(tmp_path / "n.db", "SELECT failure, fitness FROM trials")
    assert f"task {name}:bad" in failure  # the trial is stored, as failed
    assert fitness is None  # without a fitness: no average of trials can count it


def test_unknown_task_and_terrain_names_list_the_known_ones(tmp_path):
    for key, kind, known in (("world.task", "task", TASKS.names()),
                             ("world.terrain", "terrain", TERRAINS.names())):
        run = tol("simulate", "gecko7", "--set", f"{key}=moon", cwd=tmp_path)
        assert_refused(run, f"unknown {kind} 'moon'", ", ".join(known))


# -- terrains ------------------------------------------------------------------------------


@pytest.mark.parametrize("terrain", [n for n, t in TERRAINS.items()
                                     if not t.flat])
@pytest.mark.slow
def test_terrains_change_trials_and_robots_start_resting_on_them(seed_bodies, terrain):
    import mujoco

    body = seed_bodies["spider9"]
    world = WorldConfig(terrain=terrain)
    sim = build_model(body, world=world)
    data = mujoco.MjData(sim.model)
    mujoco.mj_forward(sim.model, data)
    ground = ground_of(world)
    lowest = min(data.geom_xpos[g, 2] - sim.model.geom_size[g, 2]
                 for g in range(sim.model.ngeom) if sim.model.geom_bodyid[g] > 0)
    under = ground.heights(data.xpos[sim.robot.root, None, :2])[0]
    assert lowest > under - 0.01  # not sunk into the ground (boxes may be turned)
    mujoco.mj_step(sim.model, data, 400)  # one second: it settles, not falls far
    assert abs(data.xpos[sim.robot.root, 2] - sim.model.body_pos[sim.robot.root, 2]) < 0.1
    params = np.random.default_rng(1).random((2, 18))
    flat = Evaluator(body, world=WorldConfig()).evaluate(params)
    rough = Evaluator(body, world=world).evaluate(params)
    assert all(not r.failed for r in rough)
    assert [r.value for r in rough] != [r.value for r in flat]
    other = Evaluator(body, world=override(world, {"terrain_seed": 7})).evaluate(params)
    if terrain != "slope":  # the random terrains follow their seed
        assert [r.value for r in other] != [r.value for r in rough]


def test_the_ground_is_found_under_any_point_and_slopes_rise_north():
    slope = Ground(WorldConfig(terrain="slope"))
    h = slope.heights(np.array([[0.0, -1.0], [0.0, 0.0], [0.0, 2.0]]))
    np.testing.assert_allclose(h, np.tan(np.radians(5.0)) * np.array([-1.0, 0.0, 2.0]),
                               atol=1e-9)
    assert Ground(WorldConfig()).heights(np.zeros((3, 2))).tolist() == [0.0, 0.0, 0.0]


def test_thrown_off_the_ground_is_judged_against_the_ground(seed_bodies):
    from tol.trial.result import MAX_HEIGHT, divergence

    t = np.arange(3) * 0.05
    xy = np.zeros((3, 2))
    z = np.full(3, MAX_HEIGHT + 0.5)
    assert "thrown off" in divergence(t, xy, z)
    assert divergence(t, xy, z, ground=np.full(3, 1.0)) is None  # on a hill 1 m up


@pytest.mark.slow
def test_a_terrain_of_ones_own_shows_in_pictures_and_trials(tmp_path):
    name = module(tmp_path, """
        import mujoco

        def wall(spec, seed, height=0.2):
            spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[2, 0.05, height / 2],
                                    pos=[0, 0.4, height / 2], rgba=[0.9, 0.2, 0.1, 1])
    """)
    flat = tol("simulate", "gecko7", "--seed", "3", "--json", cwd=tmp_path)
    walled = tol("simulate", "gecko7", "--seed", "3", "--json", "--set",
                      f"world.terrain={name}:wall", cwd=tmp_path)
    assert walled.code == 0, walled.err
    assert walled.json()["fitness"] != flat.json()["fitness"]
    assert walled.json()["final_position"][1] < 0.4  # it cannot pass the wall
    for extra in ([], ["--set", f"world.terrain={name}:wall"]):
        out = tmp_path / f"p{len(extra)}.png"
        assert tol("body", "picture", "gecko7", "-o", out, *extra, cwd=tmp_path).code == 0
    import cv2

    a, b = (cv2.imread(str(tmp_path / f"p{k}.png")) for k in (0, 2))
    red = lambda im: int(((im[..., 2] > 180) & (im[..., 1] < 90)).sum())  # noqa: E731
    assert red(b) > 100 * max(red(a), 1)  # the red wall is in the picture
    bad = tol("simulate", "gecko7", "--set", f"world.terrain={name}:wall", "--set",
                   "world.options.colour=1", cwd=tmp_path)
    assert_refused(bad, f"terrain {name}:wall cannot be called as wall(spec, seed")


@pytest.mark.parametrize(("body", "needle"), [
    ("    spec.option.timestep = 0.005\n", "timestep 0.0025 -> 0.005"),
    ("    spec.option.gravity = [0, 0, -1.62]\n", "gravity"),
    ("    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname='none')\n",
     "cannot compile"),
])
def test_a_terrain_that_changes_the_physics_or_does_not_compile_is_one_line(tmp_path, body,
                                                                           needle):
    """tol stores its own physics settings with every trial: a builder may add to the
    world, not change how it moves, and what it adds must compile."""
    name = module(tmp_path, f"import mujoco\n\ndef moon(spec, seed):\n{body}")
    run = tol("learn", "gecko7", "--set", f"world.terrain={name}:moon", "--db", "m.db",
              *SMALL, cwd=tmp_path)
    assert_refused(run, f"terrain {name}:moon", needle)
    assert not (tmp_path / "m.db").exists()


def test_a_task_that_cannot_take_a_trajectory_is_refused_before_any_trial(tmp_path):
    name = module(tmp_path, "def two(trajectory, target):\n    return 1.0\n")
    run = tol("learn", "gecko7", "--set", f"world.task={name}:two", "--db", "t.db", *SMALL,
              cwd=tmp_path)
    assert_refused(run, f"task {name}:two cannot be called as two(trajectory)")
    assert not (tmp_path / "t.db").exists()


def test_scenarios_refuse_a_terrain_in_one_line():
    run = tol("scenario", "fixed", "--robot", "spider9", "--weights", "spider9", "--set",
                   "world.terrain=hills")
    assert_refused(run, "flat ground only", "'hills'")


# -- module kinds --------------------------------------------------------------------------


@pytest.mark.parametrize(("change", "needle"), [
    ({"name": ""}, "module kind name ''"),
    ({"name": "../x"}, "module kind name '../x'"),
    ({"name": "a\x00b"}, "module kind name"),
    ({"new_parts": (("t_part", (0.0, 0.04, 0.03), 0.02),)}, "three lengths above 0 m"),
    ({"new_parts": (("t_part", (-0.1, 0.04, 0.03), 0.02),)}, "three lengths above 0 m"),
    ({"new_parts": (("t_part", (0.08, 0.04), 0.02),)}, "three lengths above 0 m"),
    ({"new_parts": (("t_part", (0.08, 0.04, 0.03), float("nan")),)}, "mass must be above 0"),
    ({"new_parts": ()}, "part 't_part' has no size or mass"),
    ({"parts": ()}, "it has no parts"),
    ({"grow_weight": float("nan")}, "grow weight"),
])
def test_a_kind_no_body_can_be_built_from_is_refused_naming_the_problem(change, needle):
    from dataclasses import replace

    from tol.core.errors import InputError
    from tol.genome.modules import KINDS, SLOTS, ModuleKind, register_kind

    good = ModuleKind("t_kind", parts=("t_part",), child_slots=(1,), attach_slots=SLOTS,
                      orientations=(0,), grown_orientations=(0,),
                      new_parts=(("t_part", (0.08, 0.04, 0.03), 0.02),))
    with pytest.raises(InputError) as refused:
        register_kind(replace(good, **change))
    assert needle in str(refused.value) and "\n" not in str(refused.value)
    assert replace(good, **change).name not in KINDS


def test_a_kind_defined_here_is_built_mutated_and_stored(tmp_path):
    from tol.body.random import random_genome
    from tol.db.session import open_database
    from tol.evolution.config import ReproductionConfig
    from tol.evolution.reproduction import make_child
    from tol.genome import add_module, new_genome
    from tol.genome.graph import module_stats
    from tol.genome.io import genome_facts
    from tol.genome.modules import (
        FRONT_SLOT,
        KINDS,
        LEFT_SLOT,
        ORIENTATIONS,
        SLOTS,
        ModuleKind,
        register_kind,
    )

    long = register_kind(ModuleKind(
        "test_long_brick", parts=("test_long",), child_slots=(FRONT_SLOT, LEFT_SLOT),
        attach_slots=SLOTS, orientations=ORIENTATIONS, grown_orientations=(0,),
        grow_weight=0.5, new_parts=(("test_long", (0.082, 0.041, 0.0355), 0.02),)))
    try:
        g = new_genome("long")
        add_module(g, "core", FRONT_SLOT, "h", "hinge")
        add_module(g, "h", FRONT_SLOT, "l", long.name)
        body = build_body(g)
        (box,) = [b for b in body.boxes if b.module == "l"]
        assert box.size[0] == pytest.approx(0.082) and box.mass == pytest.approx(0.02)
        rng = np.random.default_rng(0)
        grown = [random_genome(rng, 12) for _ in range(5)]
        assert any(module_stats(x)["counts"].get(long.name) for x in grown)
        children = [make_child(grown[0], grown[1], rng, ReproductionConfig()).genome
                    for _ in range(5)]
        for c in children:  # every module of every child has its boxes in the body
            assert {b.module for b in build_body(c).boxes} == set(c.nodes)
        db = open_database(str(tmp_path / "k.db"))
        with db.session() as s:
            db.genome_id(s, genome_facts(g))
            s.commit()
        ((counts, bricks, hinges),) = stored(tmp_path / "k.db",
                                             "SELECT counts, bricks, hinges FROM genomes")
        assert json.loads(counts) == {"core": 1, "hinge": 1, long.name: 1}
        assert (bricks, hinges) == (1, 1)  # a long brick is passive: counted with bricks
        db.close()
    finally:
        KINDS.unregister(long.name)


def test_an_experiment_whose_newborns_all_fail_is_one_line_and_stored_as_failed(tmp_path):
    from tests.cli import tiny_experiment

    name = module(tmp_path, "def bad(trajectory):\n    raise ValueError('always')\n")
    file = tmp_path / "dead.toml"
    file.write_text(tiny_experiment("dead", 2, extra=f'[world]\ntask = "{name}:bad"\n'))
    run = tol("evolve", file, "--db", "d.db", "--quiet", cwd=tmp_path)
    assert_refused(run, "no newborn of generation 0 could learn", f"task {name}:bad",
                   "always", "stored as failed")
    assert stored(tmp_path / "d.db", "SELECT status FROM experiments") == [("failed",)]


@pytest.mark.slow
def test_an_execution_engine_of_ones_own_runs_the_jobs_and_a_bad_one_is_one_line(tmp_path):
    """The executor is a part too (a GPU batch engine would be one): found by name, made
    before anything is stored, and what it gives must run jobs."""
    from tests.cli import tiny_experiment

    name = module(tmp_path, """
        from tol.execution.local import SerialExecutor

        def here(execution):
            return SerialExecutor()

        def nothing(execution):
            return 3
    """)
    file = tmp_path / "e.toml"
    file.write_text(tiny_experiment("eng", 2))
    run = tol("evolve", file, "--db", "e.db", "--executor", f"{name}:here", "--quiet",
              cwd=tmp_path)
    assert run.code == 0, run.err
    bad = tol("evolve", file, "--db", "b.db", "--executor", f"{name}:nothing", cwd=tmp_path)
    assert_refused(bad, f"execution engine {name}:nothing gave int, not an executor")
    assert_refused(tol("evolve", file, "--db", "b.db", "--executor", "moon", cwd=tmp_path),
                   "unknown execution engine 'moon'", "local, ray")
    assert not (tmp_path / "b.db").exists()
