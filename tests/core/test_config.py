"""The configuration tree: one definition per setting, parsed, checked, printed, derived."""

from __future__ import annotations

import argparse
import json
import re
import sqlite3

import pytest

from tests.cli import ROOT, assert_refused, tol
from tol.cli.main import build_parser
from tol.core.errors import InputError
from tol.core.settings import (
    ConfigError,
    default_of,
    differences,
    from_dict,
    override,
    parse_value,
    to_dict,
    to_toml,
    toml_value,
)
from tol.evolution.experiment import ExperimentConfig, load_experiment
from tol.lab.comparison.config import ComparisonConfig, load_comparison
from tol.lab.settings_files import load_learning
from tol.learn.base import BOConfig
from tol.learn.config import RunConfig
from tol.learn.learners.bo import BayesianOptimizer
from tol.scenario.config import Settings

NESTED = """
name = "nested"
generations = 0
[population]
size = 1
offspring = 1
initial = ["gecko7"]
[selection]
tournament = 1
[learning]
budget = 17
[learning.trial]
duration = 1.0
[learning.bo]
kappa = 2.0
[learning.ea]
population = 12
[learning.bea]
switch_after = 6
[execution]
workers = 1
"""


@pytest.mark.slow
def test_nested_settings_reach_the_learner_and_the_database(tmp_path):
    path = tmp_path / "nested.toml"
    path.write_text(NESTED)
    db = tmp_path / "n.db"
    run = tol("evolve", path, "--db", db, "--quiet")
    assert run.code == 0, run.err
    with sqlite3.connect(db) as con:
        (config,) = con.execute("SELECT config FROM learning_runs").fetchone()
        phases = [p for (p,) in con.execute('SELECT phase FROM trials ORDER BY "index"')]
        (stored,) = con.execute("SELECT config FROM experiments").fetchone()
    config = json.loads(config)
    assert config["learning"]["bo"]["kappa"] == 2.0
    assert config["learning"]["ea"]["population"] == 12
    assert json.loads(stored)["learning"]["ea"]["population"] == 12
    # six BO trials, then one ES generation: 12 - 1 elite = 11 children
    assert phases == ["BO"] * 6 + ["EA"] * 11
    # resuming with another nested value is refused, naming the key
    assert_refused(tol("evolve", path, "--db", db, "--resume", "--set",
                       "learning.bo.kappa=3.0"), "learning.bo.kappa")


@pytest.mark.parametrize(("old", "new", "needle"), [
    ("kappa = 2.0", "kapa = 2.0", "learning.bo.kapa: unknown key"),
    ("duration = 1.0", "duration = 'long'", "learning.trial.duration: expected a number"),
    ("duration = 1.0", "cpg_update = 'euler'", "learning.trial.cpg_update: must be one of"),
    ("duration = 1.0", "physics = 3", "learning.trial.physics: expected a table"),
    ("population = 12", "population = 12\nelitism = 12",
     "learning.ea.elitism: must be below population"),
    ("duration = 1.0", "duration = 1e9", "learning.trial.duration: must be at most 3600"),
])
def test_a_bad_nested_key_is_refused_by_its_path_before_anything_is_written(tmp_path, old,
                                                                           new, needle):
    path = tmp_path / "bad.toml"
    path.write_text(NESTED.replace(old, new))
    db = tmp_path / "b.db"
    assert_refused(tol("evolve", path, "--db", db), str(path), needle)
    assert not db.exists()


def test_tol_config_round_trips_and_the_template_loads(tmp_path):
    first = tol("config", ROOT / "experiments/quick.toml")
    assert first.code == 0, first.err
    resolved = tmp_path / "r.toml"
    resolved.write_text(first.out)
    again = tol("config", resolved)
    assert again.out == first.out
    assert load_experiment(resolved) == load_experiment(ROOT / "experiments/quick.toml")
    template = tol("config", "--defaults")
    assert template.code == 0 and "# the experiment's random seed" in template.out
    (tmp_path / "experiment.toml").write_text(template.out)
    assert load_experiment(tmp_path / "experiment.toml") == ExperimentConfig()
    assert_refused(tol("config"), "required")


def test_every_node_round_trips_through_dicts_and_toml():
    for node in (ExperimentConfig(), ComparisonConfig(), RunConfig()):
        assert from_dict(type(node), to_dict(node)) == node
        assert from_dict(type(node), json.loads(json.dumps(to_dict(node)))) == node
    import tomllib

    exp = override(ExperimentConfig(), {"name": 'a "quoted"\tname\\', "learning.bo.kappa": 3})
    assert from_dict(ExperimentConfig, tomllib.loads(to_toml(exp))) == exp
    assert exp.learning.bo.kappa == 3.0 and isinstance(exp.learning.bo.kappa, float)


def test_values_are_checked_and_normalised():
    assert BOConfig(kappa="limbo").kappa == "limbo"
    assert BayesianOptimizer(4, 0, BOConfig(kappa=2)).kappa(100) == 2.0
    with pytest.raises(ConfigError, match="kappa: expected a number or 'limbo'"):
        BOConfig(kappa="lots")
    with pytest.raises(ConfigError, match="kappa: must be at least 0"):
        BOConfig(kappa=-1.0)
    with pytest.raises(ConfigError, match=r"learning\.trial\.physics\.timestep: must be "
                                          "positive"):
        override(ExperimentConfig(), {"learning.trial.physics.timestep": 0})
    with pytest.raises(ConfigError, match=r"seed: must be at most 2\*\*63 - 1"):
        RunConfig(seed=2**64)
    with pytest.raises(ConfigError, match=r"population\.random_modules: expected a list of 2"):
        override(ExperimentConfig(), {"population.random_modules": [1, 2, 3]})
    with pytest.raises(ConfigError, match="true or false"):
        override(ExperimentConfig(), {"reproduction.inherit": 1})
    with pytest.raises(ConfigError, match=r"learning\.boo: unknown key"):
        override(ExperimentConfig(), {"learning.boo.kappa": 1.0})
    with pytest.raises(ConfigError, match="must be a finite number"):
        override(ExperimentConfig(), {"world.target_angle": float("nan")})
    assert parse_value("2.5") == 2.5 and parse_value("limbo") == "limbo"
    assert parse_value("[1, 2]") == [1, 2]


def test_differences_name_the_changed_leaves():
    a = to_dict(ExperimentConfig())
    b = to_dict(override(ExperimentConfig(), {"learning.ea.sigma0": 0.05, "seed": 3}))
    assert differences(a, b) == ["learning.ea.sigma0", "seed"]
    assert differences(a, a) == []


def test_learn_and_compare_read_the_same_learning_table(tmp_path):
    run = load_learning(ROOT / "experiments/quick.toml")
    assert run.learning == load_experiment(ROOT / "experiments/quick.toml").learning
    cmp = load_comparison(ROOT / "experiments/bea_vs_bo_vs_ea.toml")
    assert cmp.learning.budget == 1500 and cmp.learning.bea.switch_after == 300
    assert cmp.run_config("ea", 2).learning.learner == "ea"
    (tmp_path / "typo.toml").write_text("[lerning.bo]\nkappa = 2.0\n")
    with pytest.raises(InputError, match="lerning: unknown key"):
        load_learning(tmp_path / "typo.toml")
    assert load_learning(None) == RunConfig()


def test_a_renamed_key_or_flag_is_read_by_its_new_name_with_a_note(tmp_path, capsys):
    """``learning.algorithm`` became ``learning.learner``, ``compare.algorithms``
    ``compare.learners`` and ``--algorithm`` ``--learner``: what an older tol wrote or
    printed (files, commands, stored runs) still runs, and says the new name once."""
    from tol.core.settings import has_key
    from tol.learn.config import upgrade_stored

    (tmp_path / "old.toml").write_text("[learning]\nalgorithm = 'ea'\n")
    assert load_learning(tmp_path / "old.toml").learning.learner == "ea"
    assert "note: learning.algorithm is now learning.learner" in capsys.readouterr().err
    (tmp_path / "cmp.toml").write_text("[compare]\nalgorithms = ['bo']\n")
    assert load_comparison(tmp_path / "cmp.toml").compare.learners == ("bo",)
    assert "compare.algorithms is now compare.learners" in capsys.readouterr().err
    (tmp_path / "both.toml").write_text("[learning]\nalgorithm = 'ea'\nlearner = 'bo'\n")
    with pytest.raises(InputError, match="'learner' is given twice: by its name and its old"):
        load_learning(tmp_path / "both.toml")
    assert override(RunConfig(), {"learning.algorithm": "cmaes"}).learning.learner == "cmaes"
    assert has_key(RunConfig, "learning.algorithm") and has_key(RunConfig, "learning.learner")
    assert not has_key(RunConfig, "learning.RENAMED")  # a class attribute, not a key
    stored = to_dict(RunConfig())  # as an older tol stored and exported runs: read silently
    stored["learning"] = {("algorithm" if k == "learner" else k): v
                          for k, v in stored["learning"].items()}
    stored["learning"]["algorithm"] = "ea"
    capsys.readouterr()
    assert from_dict(RunConfig, upgrade_stored(stored)).learning.learner == "ea"
    assert capsys.readouterr().err == ""
    db = tmp_path / "x.db"
    run = tol("learn", "gecko7", "--algorithm", "ea", "--budget", "2", "--duration", "0.2",
              "--db", db, "--quiet", "--json")
    assert run.code == 0, run.err
    assert "note: --algorithm is now --learner" in run.err and run.json()["learner"] == "ea"
    assert "--algorithm" not in tol("learn", "--help").out  # one name in the help


def test_tol_learn_reads_a_config_file_and_flags_override_it(tmp_path):
    cfg = tmp_path / "l.toml"
    cfg.write_text("[learning]\nlearner = 'ea'\nbudget = 9\n[learning.trial]\n"
                   "duration = 1.0\n[learning.ea]\npopulation = 4\n")
    db = tmp_path / "l.db"
    out = tol("learn", "gecko7", "--config", cfg, "--budget", "7", "--db", db, "--json",
              "--quiet", "--set", "learning.ea.mutation_rate=1.0")
    assert out.code == 0, out.err
    with sqlite3.connect(db) as con:
        (config,) = con.execute("SELECT config FROM learning_runs").fetchone()
        n = con.execute("SELECT COUNT(*) FROM trials").fetchone()[0]
    config = json.loads(config)
    assert config["learning"]["learner"] == "ea" and config["learning"]["budget"] == 7
    assert config["learning"]["ea"] == {**config["learning"]["ea"], "population": 4,
                                        "mutation_rate": 1.0}
    assert n == 7
    cfg.write_text("[learning.ea]\npopulaton = 4\n")
    assert_refused(tol("learn", "gecko7", "--config", cfg, "--db", db),
                   "learning.ea.populaton: unknown key")
    assert_refused(tol("learn", "gecko7", "--db", db, "--set", "learning.bo"), "KEY=VALUE")


def _subcommands(parser: argparse.ArgumentParser):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield name, sub
                for inner, subsub in _subcommands(sub):
                    yield f"{name} {inner}", subsub


# Options with defaults of their own (from their own modules) that are not settings of a
# configuration tree.
NOT_SETTINGS = {"--width", "--height", "--n", "-n", "--help", "--reps", "--seed"}


def test_every_cli_default_is_the_trees():
    """Options that set a tree key show the tree's default and have none of their own; no
    other option carries a default of its own under the name of a setting."""
    leaves = set()
    for node in (ExperimentConfig(), ComparisonConfig(), Settings()):
        leaves |= {k.rsplit(".", 1)[-1] for k in _flat_keys(node)}
    checked = set()
    for command, sub in _subcommands(build_parser()):
        for action in sub._actions:
            key = getattr(action, "setting", None)
            if key is None:
                flag = action.option_strings[-1] if action.option_strings else ""
                name = flag.lstrip("-").replace("-", "_")
                own = action.default not in (None, False, [], argparse.SUPPRESS)
                assert not (own and name in leaves and flag not in NOT_SETTINGS), (command, flag)
                continue
            checked.add((command, key))
            assert action.default is None, (command, key)
            shown = re.search(r"(?:default: |else )(.*)\)$", action.help)
            assert shown, (command, key, action.help)
            default = default_of(action.root, key)
            assert shown.group(1) == ("unset" if default is None else toml_value(default)), \
                (command, key)
    assert {("learn", "learning.budget"), ("evolve", "learning.budget"),
            ("simulate", "learning.trial.duration"), ("bench", "duration"),
            ("scenario", "duration"),
            ("compare", "execution.workers"), ("learn", "workers")} <= checked


def _flat_keys(node) -> list[str]:
    from tol.core.settings import flatten

    return list(flatten(to_dict(node)))


def test_the_shipped_experiment_files_load(tmp_path):
    from tol.core.shipped import EXPERIMENTS
    from tol.lab.study.config import load_study

    files = sorted(EXPERIMENTS.glob("**/*.toml"))
    assert {p.stem for p in files} >= {"quick", "bea_vs_bo_vs_ea", "lamarck_vs_darwin"}
    for path in files:
        text = path.read_text()
        if "[compare]" in text:
            load_comparison(path)
        elif "[study]" in text:
            cfg, arms = load_study(path)
            assert len(arms) == len(cfg.study.experiments) >= 2  # one arm per file
        else:
            load_experiment(path)


def test_edge_values_are_one_line_refusals(tmp_path):
    path = tmp_path / "edge.toml"
    path.write_text(NESTED.replace("kappa = 2.0", "kappa = 1" + "0" * 400))
    assert_refused(tol("evolve", path, "--db", tmp_path / "e.db"),
                   "learning.bo.kappa: expected a number or 'limbo'")
    path.write_text(NESTED.replace("duration = 1.0", "duration = 1.0\ncontrol_hz = 30.0"))
    assert_refused(tol("evolve", path, "--db", tmp_path / "e.db"),
                   "learning.trial.control_hz: the control period")
    assert not (tmp_path / "e.db").exists()
    with pytest.raises(ConfigError, match=r"world\.target_angle: must be a finite number"):
        override(ExperimentConfig(), {"world.target_angle": 10**400})
    with pytest.raises(ConfigError, match=r"learning\.bo: is a table"):
        override(ExperimentConfig(), {"learning.bo": {"kappa": 2.0}})
    with pytest.raises(ConfigError, match="empty part"):
        override(ExperimentConfig(), {".seed": 1})


@pytest.mark.slow
def test_errors_name_the_flag_only_when_it_was_typed(tmp_path):
    db = tmp_path / "f.db"
    assert_refused(tol("learn", "gecko7", "--db", db, "--set", "seed=-1"), "seed: must be")
    refused = tol("learn", "gecko7", "--db", db, "--set", "seed=-1")
    assert "--seed" not in refused.err
    assert_refused(tol("learn", "gecko7", "--db", db, "--seed", "-1"), "--seed: must be")
    path = tmp_path / "n.toml"
    path.write_text(NESTED)
    assert_refused(tol("evolve", path, "--db", db, "--population", "0"),
                   "--population: must be at least 1")
    assert_refused(tol("learn", "--resume", "1", "--db", db, "--budget", "5"),
                   "--resume runs with the stored settings")
    assert_refused(tol("learn", "--db", db), "a GENOME is needed (or --resume RUN_ID)")
    assert not db.exists()


def test_names_never_become_paths_outside_their_folders(tmp_path):
    from tol.evolution.experiment import load_experiment
    from tol.lab.comparison.config import load_comparison

    exp = tmp_path / "e.toml"
    exp.write_text('name = "../../escaped"\n')
    assert load_experiment(exp).database == "database/_.._escaped.db"
    cmp = tmp_path / "c.toml"
    cmp.write_text('[compare]\nname = "../up"\nrobots = ["gecko7"]\n')
    assert str(load_comparison(cmp).output) == "experiments/results/_up"


def test_a_physics_profile_is_named_in_place_of_its_table(tmp_path):
    from tol.sim.physics import PHYSICS_PROFILES

    file = tmp_path / "p.toml"
    file.write_text('[learning.trial]\nphysics = "reference"\n')
    run = load_learning(file)
    assert run.learning.trial.physics == PHYSICS_PROFILES["reference"]  # stored whole
    assert to_dict(run)["learning"]["trial"]["physics"]["integrator"] == "RK4"
    file.write_text('[learning.trial]\nphysics = "quick"\n')
    assert_refused(tol("config", file), "learning.trial.physics: unknown physics profile "
                   "'quick' (known: " + ", ".join(PHYSICS_PROFILES))


@pytest.mark.slow
def test_config_reads_and_templates_every_kind_of_file(tmp_path):
    from tol.lab.comparison.config import load_comparison
    from tol.lab.study.config import StudyConfig

    for name, load in (("bea_vs_bo_vs_ea", load_comparison), ("quick", load_experiment)):
        first = tol("config", name)
        assert first.code == 0, first.err
        (tmp_path / f"{name}.toml").write_text(first.out)
        assert load(tmp_path / f"{name}.toml") == load(name)
    study = tol("config", ROOT / "experiments" / "terrain.toml")
    assert study.code == 0 and study.out.startswith("[study]\nname = \"terrain\"")
    for kind, cls in (("comparison", ComparisonConfig), ("study", StudyConfig)):
        template = tol("config", "--defaults", kind)
        assert template.code == 0 and template.out.startswith(f"# A {kind} file")
        import tomllib

        assert from_dict(cls, tomllib.loads(template.out)) == cls()
    assert_refused(tol("config", "--defaults", "scenario"), "invalid choice: 'scenario'",
                   "'experiment', 'comparison', 'study'")


def test_genomes_beside_a_file_are_found_from_any_folder(tmp_path, seed_genomes):
    """A genomes/ folder next to an experiment or comparison file, as the tutorial says:
    found wherever the command runs; from the file's own folder the name is kept."""
    import shutil

    from tol.genome.io import find_genome

    folder = tmp_path / "project"
    (folder / "genomes").mkdir(parents=True)
    shutil.copy(find_genome("gecko7"), folder / "genomes" / "crawler.json")
    (folder / "exp.toml").write_text('[population]\nsize = 2\noffspring = 2\n'
                                     'initial = ["genomes/crawler.json", "spider9"]\n')
    (folder / "cmp.toml").write_text('[compare]\nrobots = ["genomes/crawler.json"]\n'
                                     'learners = ["bo"]\n')
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    run = tol("config", folder / "exp.toml", cwd=elsewhere)
    assert run.code == 0, run.err
    assert 'initial = ["../project/genomes/crawler.json", "spider9"]' in run.out
    run = tol("config", folder / "cmp.toml", cwd=elsewhere)
    assert run.code == 0 and 'robots = ["../project/genomes/crawler.json"]' in run.out
    run = tol("config", "exp.toml", cwd=folder)  # from its own folder: as written
    assert run.code == 0 and 'initial = ["genomes/crawler.json", "spider9"]' in run.out


def test_the_fast_profile_is_the_one_its_committed_search_qualified():
    from tol.sim.physics import DEFAULT_PHYSICS, PHYSICS_PROFILES

    rows = [json.loads(line) for line in
            (ROOT / "experiments/results/fast_physics/search.jsonl").read_text().splitlines()]
    (row,) = [r for r in rows if r["physics"] == to_dict(PHYSICS_PROFILES["fast"])]
    assert row["qualifies"] and all(r["speedup"] >= 1.5 and r["spearman"] >= 0.95
                                    and r.get("retimed") for r in row["robots"].values())
    assert PHYSICS_PROFILES["default"] == DEFAULT_PHYSICS  # the default is not the fast one


@pytest.mark.slow
def test_tol_set_shrinks_every_command_over_files_and_flags_and_is_stored(tmp_path,
                                                                           monkeypatch):
    """``TOL_SET`` sets its keys last, where a command's settings have them: over the file
    and the typed options; the run stores the settings that ran; keys of other kinds of
    file are passed over; a misspelt key, a word that is not KEY=VALUE or a bad value is
    refused naming the variable."""
    db = tmp_path / "l.db"
    monkeypatch.setenv("TOL_SET", "learning.budget=3 learning.trial.duration=0.5 "
                                  "compare.seeds=[1] generations=2")
    out = tol("learn", "gecko7", "--budget", "40", "--db", db, "--json", "--quiet")
    assert out.code == 0, out.err
    assert "note: TOL_SET sets learning.budget=3" in out.err
    with sqlite3.connect(db) as con:
        (config,) = con.execute("SELECT config FROM learning_runs").fetchone()
        n = con.execute("SELECT COUNT(*) FROM trials").fetchone()[0]
    config = json.loads(config)
    assert (config["learning"]["budget"], config["learning"]["trial"]["duration"], n) == \
        (3, 0.5, 3)
    exp = load_experiment(ROOT / "experiments" / "quick.toml")
    assert (exp.generations, exp.learning.budget) == (2, 3)
    assert load_comparison(ROOT / "experiments" / "bea_vs_bo_vs_ea.toml").compare.seeds == (1,)
    assert tol("db", "export", db, "-o", tmp_path / "t").err == ""  # no settings: no note
    from tol.core.provenance import made_by

    assert made_by("tol compare c").startswith(  # a result's line names what set it
        "Made by `TOL_SET='learning.budget=3 learning.trial.duration=0.5 compare.seeds=[1] "
        "generations=2' tol compare c`")
    for value, needle in [("learning.budgte=3", "TOL_SET learning.budgte: a key of no "
                           "settings file"), ("learning.budget", "TOL_SET: expected KEY=VALUE"),
                          ("'learning.budget=3", "TOL_SET: not shell words")]:
        monkeypatch.setenv("TOL_SET", value)
        assert_refused(tol("learn", "gecko7", "--db", db), needle)
    monkeypatch.setenv("TOL_SET", "learning.budget=-3")
    out = tol("learn", "gecko7", "--db", db)
    assert out.code == 2 and "TOL_SET learning.budget" in out.err.splitlines()[-1], out.err
    monkeypatch.setenv("TOL_SET", "learning.budget=-3")
    with pytest.raises(InputError, match=r"quick\.toml: TOL_SET learning\.budget"):
        load_experiment(ROOT / "experiments" / "quick.toml")


def test_a_command_printed_to_go_on_carries_the_tol_set_it_ran_under(monkeypatch, capsys):
    from tol.cli.common import interrupted

    monkeypatch.setenv("TOL_SET", "study.seeds=[1]")
    monkeypatch.setattr("sys.argv", ["tol", "study", "inheritance"])
    assert interrupted() == 130
    assert capsys.readouterr().err == \
        "interrupted: continue with TOL_SET='study.seeds=[1]' tol study inheritance\n"
