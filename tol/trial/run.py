"""One trial of one controller, open loop or steering towards a target point."""

from __future__ import annotations

import time
from collections.abc import Callable

import mujoco
import numpy as np

from tol.body.layout import Body
from tol.brain.brains import resolve_brain
from tol.core.progress import estimate
from tol.sim.model import add_robot, compile_world
from tol.sim.world import add_target, check_flat, ground_of, new_world
from tol.trial.closed_loop import OracleSensor, make_agent, run_closed_loop
from tol.trial.config import TrialConfig, WorldConfig
from tol.trial.evaluate import Evaluator, check_params, finish
from tol.trial.result import TrialResult
from tol.trial.task import resolve_task


def run_trial(body: Body, params: np.ndarray, config: TrialConfig | None = None,
              target_xy: tuple[float, float] | None = None,
              world: WorldConfig | None = None) -> TrialResult:
    """A trial of one controller; with a target it steers towards it (oracle sensing)."""
    config, world = config or TrialConfig(), world or WorldConfig()
    if target_xy is None:
        return Evaluator(body, config, world=world).evaluate(params)[0]
    check_flat(world, "a trial that steers towards a target")
    start = time.perf_counter()
    p = check_params(params, resolve_brain(config.brain).n_params(body))
    spec = new_world(config.physics)
    add_robot(spec, body)
    add_target(spec, xy=target_xy)
    sim = compile_world(spec, [("", body)])
    target = mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_BODY, "target")
    agent = make_agent(sim.robot, body, p, config, OracleSensor(target))
    rec = run_closed_loop(sim, [agent], config.steps_per_control, config.control_hz)
    return finish(rec.times, rec.qpos[0], resolve_task(world.task), world, ground_of(world),
                  time.perf_counter() - start)


def seconds_per_trial(body: Body, config: TrialConfig, world: WorldConfig | None = None,
                      warm: bool = True) -> float:
    """Wall seconds one trial of this body takes on this machine now: a random controller
    timed on its second run (the first pays the process's one-time set-up, a quarter of a
    second); what a long command's first estimate starts from. ``warm`` False times the
    first run, set-up included: for a trial so long (the reference physics') that a second
    would cost more than the set-up it leaves out."""
    evaluator = Evaluator(body, config, world=world)
    row = np.random.default_rng(0).random((1, evaluator.n_params))
    if warm:
        evaluator.evaluate(row)
    start = time.perf_counter()
    evaluator.evaluate(row)
    return time.perf_counter() - start


def trial_estimate(bodies: Callable[[], list[Body]], config: TrialConfig,
                   world: WorldConfig | None, trials: int, workers: int, measured: str) -> str:
    """A long command's first estimate (:func:`tol.core.progress.estimate`) at the mean time
    one trial of each body takes here; parts that fail (a user's brain, task or terrain)
    leave it to the pace, since the run itself records what is wrong with them."""
    try:
        seconds = [seconds_per_trial(body, config, world) for body in bodies()]
    except Exception as e:  # recorded by the run that meets it, not fatal here
        return f"none before the first trial ({type(e).__name__}: {e})"
    return estimate(trials, sum(seconds) / len(seconds), workers, measured)
