"""The learners: the ask/tell contract, BO, the ES and its gain control, the BEA."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from tol.learn import BEA, BEAConfig, BOConfig, EAConfig, EvolutionStrategy, replay
from tol.learn.base import LEARNERS
from tol.learn.config import LearningConfig
from tol.learn.learners.bea import gain_switch, transfer
from tol.learn.learners.bo import BayesianOptimizer
from tol.learn.learners.ea import gain_step, reflect, stall_length
from tol.learn.registry import PHASE_LENGTH, resolve

D = 6


def sphere(x: np.ndarray) -> np.ndarray:
    return -np.sum((np.atleast_2d(x) - 0.3) ** 2, axis=1)


def drive(opt, f, budget: int) -> list[np.ndarray]:
    asked, n = [], 0
    while n < budget:
        x = opt.ask()[: budget - n]
        asked.append(x)
        opt.tell(x, f(x))
        n += len(x)
    return asked


# Every built-in learner, as the registry builds it (BO's candidates and the BEA's switch
# shrunk so that the contract tests are quick): a learner registered is a learner tested.
SMALL = replace(LearningConfig(), bo=BOConfig(candidates=200),
                bea=BEAConfig(switch_after=15)).tables()
BUILT = {name: (lambda seed, name=name: resolve(name).build(D, seed, SMALL, {}))
         for name in LEARNERS.names()}


@pytest.mark.parametrize("name", BUILT)
def test_ask_tell_contract(name):
    opt = BUILT[name](0)
    for _ in range(6):
        x = opt.ask()
        assert x.ndim == 2 and x.shape[1] == D and len(x) >= 1
        assert ((x >= 0) & (x <= 1)).all()
        assert isinstance(opt.phase, str) and 0 < len(opt.phase) <= PHASE_LENGTH
        opt.tell(x, sphere(x))
    bx, by = opt.best()
    assert by == pytest.approx(float(sphere(bx)[0]))


def test_every_learner_has_what_the_lists_and_tables_ask_of_it():
    """A built-in learner's class says how it is shown and built; its table, declared on
    the registry, is derived."""
    tables = LEARNERS.tables()
    assert set(tables) == set(LEARNERS.names())  # every built-in learner has a table
    for name, cls in LEARNERS.items():
        assert cls.name == name and isinstance(cls.colour, str) and cls.cost >= 0
        node, about = tables[name]
        assert isinstance(getattr(LearningConfig(), name), node) and about
        assert set(cls.uses) <= set(LEARNERS.names())
        first = getattr(cls, "starts_as", None)
        assert first is None or (first in LEARNERS.names() and callable(cls.prefix))


@pytest.mark.parametrize("name", BUILT)
def test_same_seed_same_run_other_seed_other_run(name):
    a = np.vstack(drive(BUILT[name](3), sphere, 40))
    b = np.vstack(drive(BUILT[name](3), sphere, 40))
    c = np.vstack(drive(BUILT[name](4), sphere, 40))
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)


@pytest.mark.parametrize("name", BUILT)
def test_rebuilt_from_stored_trials(name):
    """A run killed after 33 trials (mid-batch) is rebuilt and continues identically."""
    whole = np.vstack(drive(BUILT[name](5), sphere, 60))
    stored = whole[:33]
    rebuilt = BUILT[name](5)
    done, cut = replay(rebuilt, stored, sphere(stored))
    assert 33 - 10 < done <= 33  # whole batches replayed; a cut batch handed back
    assert (cut is None) == (done == 33)
    if cut is not None:
        np.testing.assert_array_equal(cut[: 33 - done], stored[done:])
    rest = np.vstack(drive(rebuilt, sphere, 60 - done))
    np.testing.assert_array_equal(rest, whole[done:])


def test_gp_gradients_match_finite_differences():
    from tol.learn.gp import GaussianProcess

    rng = np.random.default_rng(3)
    gp = GaussianProcess(4, length=0.3)
    for x in rng.random((40, 4)):
        gp.add(x, float(np.sin(5 * x).sum()))
    xs = rng.random((6, 4))
    mu, sd, dmu, dsd = gp.predict_grad(xs)
    mu2, sd2 = gp.predict(xs)
    np.testing.assert_allclose(mu, mu2, rtol=1e-9)
    np.testing.assert_allclose(sd, sd2, rtol=1e-9)
    h = 1e-6
    for j in range(4):
        step = np.zeros(4)
        step[j] = h
        up, down = gp.predict(xs + step), gp.predict(xs - step)
        np.testing.assert_allclose(dmu[:, j], (up[0] - down[0]) / (2 * h), rtol=1e-4, atol=1e-6)
        np.testing.assert_allclose(dsd[:, j], (up[1] - down[1]) / (2 * h), rtol=1e-4, atol=1e-6)


def test_bo_initial_design_is_a_latin_hypercube():
    bo = BayesianOptimizer(4, 0, BOConfig(initial_samples=10))
    x = np.vstack([bo.ask() for _ in range(1)] + [bo._design])
    design = bo._design
    for dim in range(4):
        assert sorted(np.floor(design[:, dim] * 10).astype(int)) == list(range(10))
    assert x.shape[1] == 4


def test_bo_inherited_points_open_the_design():
    first = np.full((2, D), 0.25)
    bo = BayesianOptimizer(D, 0, BOConfig(initial_samples=5), initial=first)
    got = [bo.ask() for _ in range(1)]
    np.testing.assert_array_equal(got[0][0], first[0])
    assert len(bo._design) == 5


def test_bo_kappa_grows_with_the_data_and_steers_exploration():
    """Limbo's GP-UCB schedule: more exploration weight with more observations and more
    dimensions (so BO keeps probing), a number given is used as it is; and the weight is
    what it says: kappa 0 asks where the mean is highest, a large one where the GP is
    least sure."""
    small, large = BayesianOptimizer(4, 0), BayesianOptimizer(18, 0)
    assert small.kappa(10) < small.kappa(300) < small.kappa(1000)
    assert small.kappa(300) < large.kappa(300)
    assert BayesianOptimizer(18, 0, BOConfig(kappa=2.0)).kappa(300) == 2.0
    rng = np.random.default_rng(5)
    x = rng.random((12, 2)) * 0.5  # every sample in the lower-left quarter
    y = -np.sum((x - 0.25) ** 2, axis=1)
    asked = {}
    for kappa in (0.0, 50.0):
        bo = BayesianOptimizer(2, 0, BOConfig(kappa=kappa, initial_samples=1))
        bo.tell(x, y)
        asked[kappa] = bo.ask()[0]
    mu, sd = bo.gp.predict(np.vstack([asked[0.0], asked[50.0]]))
    assert mu[0] > mu[1] and sd[1] > sd[0]
    assert np.linalg.norm(asked[0.0] - 0.25) < 0.2 < np.linalg.norm(asked[50.0] - 0.25)


def test_bo_beats_random_search():
    rng = np.random.default_rng(0)
    random_best = sphere(rng.random((60, D))).max()
    bo = BayesianOptimizer(D, 0, BOConfig(candidates=300))
    drive(bo, sphere, 60)
    assert bo.best()[1] > random_best


def test_bo_batch_is_diverse():
    bo = BayesianOptimizer(D, 0, BOConfig(initial_samples=4, batch=3, candidates=200))
    drive(bo, sphere, 8)
    x = bo.ask()
    assert len(x) == 3
    assert np.min([np.linalg.norm(x[i] - x[j]) for i in range(3) for j in range(i)]) > 1e-3
    assert bo.n == 8  # fantasies are dropped


def test_ea_generation_elitism_and_population():
    ea = EvolutionStrategy(D, 0)
    first = ea.ask()
    assert len(first) == 10
    ea.tell(first, sphere(first))
    best_before = ea.best()[1]
    children = ea.ask()
    assert len(children) == 9  # one elite survives
    ea.tell(children, np.full(9, -100.0))  # all children terrible
    assert ea.best()[1] == best_before
    assert len(ea.pop_f) == 10


def test_ea_survivor_rules_comma_and_plus():
    def after_bad_children(survivors: str) -> tuple[np.ndarray, np.ndarray]:
        ea = EvolutionStrategy(D, 0, EAConfig(survivors=survivors))
        first = ea.ask()
        ea.tell(first, sphere(first))
        parents = np.sort(ea.pop_f)
        kids = ea.ask()
        worst_beaten = np.full(len(kids), -100.0)
        worst_beaten[0] = parents[0] + 1e-3  # one child beats the worst parent only
        ea.tell(kids, worst_beaten)
        return parents, np.sort(ea.pop_f)

    parents, comma = after_bad_children("comma")  # the elite and all nine children
    assert comma[-1] == parents[-1] and np.sum(comma == -100.0) == 8
    parents, plus = after_bad_children("plus")  # mu + lambda: the worst parent is replaced
    np.testing.assert_array_equal(plus, np.sort([*parents[1:], parents[0] + 1e-3]))


def test_ea_mutation_rate_is_respected():
    ea = EvolutionStrategy(D, 0, EAConfig(mutation_rate=0.8))
    x = ea.ask()
    ea.tell(x, sphere(x))
    mutated = total = 0
    for _ in range(60):
        ea.pop_sigma[:] = 0.1  # unmutated children inherit exactly the parents' sigma
        kids = ea.ask()
        mutated += int(np.sum(np.any(ea._pending_sigma != 0.1, axis=1)))
        total += len(kids)
        ea.tell(kids, sphere(kids))
    assert mutated / total == pytest.approx(0.8, abs=0.05)


def test_ea_tournament_prefers_the_fitter():
    ea = EvolutionStrategy(D, 0)
    ea.tell(np.random.default_rng(0).random((10, D)), np.arange(10.0))
    rng = np.random.default_rng(1)
    picks = [ea._tournament(rng) for _ in range(2000)]
    # size-2 tournament: P(pick i) = (2i + 1) / 100 for ranks 0..9
    assert np.mean(picks) == pytest.approx(sum(i * (2 * i + 1) / 100 for i in range(10)), abs=0.2)


def test_gain_control_shrinks_on_fast_progress_and_grows_on_stalls():
    c = EAConfig(window=3, patience=4, shrink=0.8, grow=1.5, g_min=0.25, g_max=2.0)
    evals = [0, 9, 18, 27, 36, 45]
    accelerating = [0.0, 0.0, 0.0, 0.1, 0.5, 1.0]
    assert gain_step(1.0, accelerating, evals, c) == pytest.approx(0.8)
    steady = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0]  # recent gain equals the run's
    assert gain_step(1.0, steady, evals, c) == 1.0
    stall = [0.0, 1.0, 1.0, 1.0, 1.0, 1.0]  # no new best for 4 generations
    assert stall_length(stall) == 4
    assert gain_step(1.0, stall, evals, c) == pytest.approx(1.5)
    assert gain_step(2.0, stall, evals, c) == 2.0  # bounded
    assert gain_step(0.25, accelerating, evals, c) == 0.25
    short_stall = [0.0, 0.0, 0.5, 1.0, 1.0, 1.0]  # 2 generations: not yet a stall
    assert gain_step(1.0, short_stall, evals, c) == 1.0


def test_gain_factor_scales_the_mutation_steps():
    def spread(g):
        ea = EvolutionStrategy(D, 0, EAConfig(mutation_rate=1.0))
        x = ea.ask()
        ea.tell(x, sphere(x))
        ea.g = g
        return np.std(ea.ask() - ea.pop_x[: 9])
    assert spread(2.0) > spread(0.25)


def test_reflect_folds_into_the_unit_cube():
    np.testing.assert_allclose(reflect(np.array([-0.2, 0.5, 1.3, 2.4])), [0.2, 0.5, 0.7, 0.4])


def test_bea_switches_after_the_configured_evaluations():
    bea = BEA(D, 0, BEAConfig(switch_after=20), BOConfig(candidates=200))
    phases = []
    n = 0
    while n < 40:
        phases.append(bea.phase)
        x = bea.ask()
        bea.tell(x, sphere(x))
        n += len(x)
    assert bea.switch_at == 20
    assert phases[:20] == ["BO"] * 20 and phases[20] == "EA"
    # the EA started from the K-means transfer of BO's samples
    x0, _ = transfer(bea.bo.gp.x, bea.bo.gp.y, 10, 0.5, 0)
    assert len(x0) == 10


def test_transfer_takes_the_best_of_each_cluster_of_the_top_half():
    rng = np.random.default_rng(0)
    centres = np.eye(3)[:, :2] * 0.8 + 0.1
    x = np.vstack([c + 0.01 * rng.standard_normal((10, 2)) for c in centres])
    y = rng.random(30)
    y[[3, 14, 25]] = [5.0, 6.0, 7.0]  # one champion per cluster
    _, y0 = transfer(x, y, 3, 0.5, seed=0)
    assert sorted(y0.tolist()) == [5.0, 6.0, 7.0]
    assert y0[0] == 7.0  # best first
    # only the top half is clustered: the worst samples never come through
    _, y1 = transfer(x, y, 10, 0.5, seed=0)
    assert len(y1) == 10 and y1.min() >= np.sort(y)[15]


def test_gain_switch_rule():
    seconds = [1.0] * 60
    sim = [1.0] * 60
    improving = list(np.linspace(0, 1, 60))
    assert not gain_switch(improving, seconds, sim, initial_samples=10, window=20,
                           ea_efficiency=0.5)
    plateau = list(np.minimum(np.linspace(0, 2, 60), 1.0))  # gains stopped half-way
    assert gain_switch(plateau, seconds, sim, initial_samples=10, window=20,
                           ea_efficiency=0.5)
    # BO improving as fast as ever but costing ten times its trials: the EA wins
    costly = [10.0] * 60
    assert gain_switch(improving, costly, sim, initial_samples=10, window=20,
                           ea_efficiency=0.5)


def test_bea_gain_mode_switches_early_on_a_plateau():
    plateau = lambda x: np.minimum(sphere(x), -0.5)  # noqa: E731 - nothing to gain beyond -0.5
    bea = BEA(D, 0, BEAConfig(switch="gain", switch_after=200, window=10, min_bo=20),
              BOConfig(candidates=100))
    n = 0
    while n < 120 and bea.phase == "BO":
        x = bea.ask()
        bea.tell(x, plateau(x), sim_seconds=np.full(len(x), 0.2))
        n += len(x)
    assert bea.phase == "EA" and 20 <= bea.switch_at < 200
