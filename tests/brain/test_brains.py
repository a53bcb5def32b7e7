"""Brains as parts: the registry's contract for every brain, the sine brain learning, a
brain of the user's learning, replaying and inherited, and brains that break the contract
refused in one line naming them."""

from __future__ import annotations

import json
import sqlite3
import textwrap
import uuid
from dataclasses import replace

import numpy as np
import pytest

from tests.cli import assert_refused, tiny_experiment, tol
from tol.brain.brains import resolve_brain
from tol.brain.registry import BRAINS, DEFAULT_BRAIN
from tol.trial.config import TrialConfig
from tol.trial.evaluate import Evaluator

SMALL = ["--budget", "6", "--duration", "2", "--quiet"]


def module(folder, source: str) -> str:
    name = f"brain_{uuid.uuid4().hex[:8]}"
    (folder / f"{name}.py").write_text(textwrap.dedent(source))
    return name


@pytest.mark.parametrize("name", BRAINS.names())
def test_every_brain_keeps_the_contract(seed_bodies, name):
    """Each registered brain: its count, outputs of the right shape in [-1, 1], the same
    for the same parameters, and one key per parameter for inheritance."""
    brain, trial = resolve_brain(name), TrialConfig(duration=3.0)
    for body in seed_bodies.values():
        n = brain.n_params(body)
        params = np.random.default_rng(2).random((4, n))
        out = brain.outputs(body, params, trial, trial.n_controls)
        assert out.shape == (4, trial.n_controls, len(body.joints))
        assert np.isfinite(out).all() and np.abs(out).max() <= 1.0
        assert np.array_equal(out, brain.outputs(body, params, trial, trial.n_controls))
        assert not np.array_equal(out[0], out[1])  # the parameters matter
        assert len(set(brain.param_keys(body))) == n


def test_the_default_brain_is_the_papers_cpg(seed_bodies):
    from tol.brain.cpg import CPGNetwork

    body = seed_bodies["spider9"]
    net = CPGNetwork.from_body(body)
    assert TrialConfig().brain == DEFAULT_BRAIN == "cpg"
    assert Evaluator(body).n_params == net.n_oscillators + len(net.pairs) == 9 + 9


@pytest.mark.slow
def test_the_sine_brain_learns_replays_and_is_inherited(tmp_path):
    run = tol("learn", "gecko7", "--set", "learning.trial.brain=sine", "--db", "s.db",
              "-o", "w.json", "--seed", "3", *SMALL, "--json", cwd=tmp_path)
    assert run.code == 0, run.err
    weights = json.loads((tmp_path / "w.json").read_text())["weights"]
    assert len(weights) == 3 * 6  # gecko7 has 6 hinges
    replayed = tol("simulate", "w.json", cwd=tmp_path)
    assert replayed.code == 0 and "replayed to every digit" in replayed.out, replayed.err
    exp = tmp_path / "sine.toml"
    exp.write_text(tiny_experiment("sine", 2).replace("[learning.trial]\n",
                                                      '[learning.trial]\nbrain = "sine"\n'))
    evolved = tol("evolve", exp, "--db", "e.db", "--quiet", cwd=tmp_path)
    assert evolved.code == 0, evolved.err
    with sqlite3.connect(tmp_path / "e.db") as con:
        inherited = [n for (n,) in con.execute("SELECT inherited FROM individuals")]
    assert any(inherited)  # children took their parents' sine parameters by their keys


SQUARE = """
    import numpy as np

    class Square:
        \"\"\"A square wave per hinge: its phase is the one parameter.\"\"\"

        @staticmethod
        def n_params(body):
            return len(body.joints)

        @staticmethod
        def outputs(body, params, trial, n_steps):
            t = np.arange(n_steps) / trial.control_hz
            return np.sign(np.sin(2 * np.pi * (t[None, :, None] + params[:, None, :])))

        @staticmethod
        def param_keys(body):
            return [j.grid for j in body.joints]
"""


@pytest.mark.slow
def test_a_brain_of_ones_own_learns_is_recorded_and_checked_on_replay(tmp_path):
    name = module(tmp_path, SQUARE)
    run = tol("learn", "gecko7", "--set", f"learning.trial.brain={name}:Square", "--db",
              "u.db", "-o", "w.json", *SMALL, cwd=tmp_path)
    assert run.code == 0, run.err
    with sqlite3.connect(tmp_path / "u.db") as con:
        (sources,) = con.execute("SELECT sources FROM learning_runs").fetchone()
    assert json.loads(sources)["brain"]["module"] == name
    assert "replayed to every digit" in tol("simulate", "w.json", cwd=tmp_path).out
    source = tmp_path / f"{name}.py"
    source.write_text(source.read_text().replace("2 * np.pi", "3 * np.pi"))
    assert_refused(tol("simulate", "w.json", cwd=tmp_path), f"{name}:Square is not the code")


@pytest.mark.parametrize(("body", "needle"), [
    ("def n_params(body): return -1\ndef outputs(body, params, trial, n): return 0\n",
     "n_params() returned -1, not a count"),
    ("def n_params(body): return 2\n"
     "def outputs(body, params, trial, n): return np.zeros((len(params), n, 1))\n",
     "outputs() returned float64 of shape"),
    ("def n_params(body): return 2\n"
     "def outputs(body, params, trial, n): return np.full((len(params), n, "
     "len(body.joints)), 2.0)\n", "outside [-1, 1]"),
    ("def n_params(body): raise KeyError('hinges')\ndef outputs(body, params, trial, n): 0\n",
     "in n_params(), failed (KeyError: 'hinges')"),
    ("def outputs(body, params, trial, n): return 0\n", "has no n_params"),
])
def test_a_brain_that_breaks_the_contract_is_one_line_naming_it(tmp_path, body, needle):
    name = module(tmp_path, "import sys\nimport numpy as np\n" + body
                  + "B = sys.modules[__name__]  # the module itself is the brain\n")
    run = tol("learn", "gecko7", "--set", f"learning.trial.brain={name}:B", "--db", "b.db",
              *SMALL, cwd=tmp_path)
    assert_refused(run, f"brain {name}:B", needle)


def test_a_brain_without_keys_cannot_be_inherited_and_says_so(seed_bodies, tmp_path,
                                                              monkeypatch):
    monkeypatch.chdir(tmp_path)
    name = module(tmp_path, SQUARE.replace("def param_keys", "def _keys"))
    brain = resolve_brain(f"{name}:Square")
    from tol.core.errors import InputError
    from tol.evolution.inheritance import inherit

    with pytest.raises(InputError, match="cannot be inherited: it has no param_keys"):
        inherit(seed_bodies["gecko7"], [(seed_bodies["gecko7"], np.full(6, 0.5))],
                np.random.default_rng(0), brain)


def test_scenarios_steer_any_brain(seed_bodies):
    """Steering scales each side's outputs, whatever brain made them."""
    from tol.trial.run import run_trial

    body = seed_bodies["gecko7"]
    trial = replace(TrialConfig(duration=3.0), brain="sine")
    params = np.random.default_rng(5).random(resolve_brain("sine").n_params(body))
    steered = run_trial(body, params, trial, target_xy=(0.5, 1.0))
    assert steered.failure is None and steered.xy.shape[1] == 2
