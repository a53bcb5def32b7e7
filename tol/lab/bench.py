"""Measurements behind ``tol bench``: trial speed, its overhead over bare physics,
parallel throughput, and the fidelity of the default physics against a fine reference:
how it ranks random controllers and, given a database of learning runs, the gaits
learning found.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import TYPE_CHECKING, Any

from tol.core.errors import InputError
from tol.core.progress import clock, time_left
from tol.core.provenance import machine
from tol.core.settings import to_dict
from tol.core.text import counted
from tol.genome.names import SEED_ROBOTS
from tol.sim.physics import REFERENCE_PHYSICS, Physics
from tol.trial.config import TrialConfig

if TYPE_CHECKING:
    import numpy as np

    from tol.body.layout import Body
    from tol.db.session import Database


REPS = 9  # trials timed per robot; the median is reported
BATCH, PAIRS = 16, 5  # throughput: a batch of trials timed on 1 and 2 workers, PAIRS times
CONTROLLERS = 20  # random controllers ranked under both physics
PER_RUN = 5  # learned gaits taken from each learning run, over its range of fitness


def trial_speed(body: Body, config: TrialConfig, reps: int = REPS,
                seed: int = 0) -> dict[str, float]:
    """Median wall time of one trial on one core, and what the physics in it costs.

    The overhead is measured inside each trial (the C rollout against everything else:
    the CPG, the control expansion, the trajectory and fitness), so the machine's noise
    cancels out. As a cross-check, the same controls are also stepped on their own by
    ``mujoco.rollout`` (bare physics, nothing else), interleaved with the trials.
    """
    import mujoco
    import numpy as np  # here, as MuJoCo: the sizes above are read by every --help
    from mujoco import rollout

    from tol.trial.evaluate import Evaluator  # here: it loads MuJoCo

    ev = Evaluator(body, config, threads=1)
    params = np.random.default_rng(seed).random((reps, ev.n_params))
    ev.evaluate(params[:1])  # warm up
    trial, inside, bare = [], [], []
    for p in params:
        t = time.perf_counter()
        ev.evaluate(p)
        trial.append(time.perf_counter() - t)
        inside.append(ev.last_physics_seconds)
        controls = np.repeat(ev.controls(p), config.steps_per_control, axis=1)
        data = mujoco.MjData(ev.sim.model)
        t = time.perf_counter()
        rollout.rollout(ev.sim.model, data, ev.scene(ev.world.terrain_seed).initial, controls)
        bare.append(time.perf_counter() - t)
    overhead = statistics.median(t / i - 1.0 for t, i in zip(trial, inside, strict=True))
    steps = config.n_controls * config.steps_per_control
    t_bare = statistics.median(bare)
    return {"trial_seconds": statistics.median(trial), "bare_physics_seconds": t_bare,
            "overhead": overhead, "physics_steps": steps,
            "microseconds_per_step": 1e6 * t_bare / steps}


def throughput(body: Body, config: TrialConfig, batch: int = BATCH, pairs: int = PAIRS,
               seed: int = 1) -> dict[str, float]:
    """Trials per second with 1 and 2 worker threads, and the speedup.

    The two are timed back to back, ``pairs`` times, and the speedup is the median of
    the paired ratios: on a shared virtual machine a single pair can be off by 20 %.
    """
    import numpy as np

    from tol.trial.evaluate import Evaluator  # here: it loads MuJoCo
    evs = {w: Evaluator(body, config, threads=w) for w in (1, 2)}
    params = np.random.default_rng(seed).random((batch, evs[1].n_params))
    for w, ev in evs.items():
        ev.evaluate(params[:w])
    rates: dict[int, list[float]] = {1: [], 2: []}
    for _ in range(pairs):
        for w, ev in evs.items():
            t = time.perf_counter()
            ev.evaluate(params)
            rates[w].append(batch / (time.perf_counter() - t))
    ratios = [b / a for a, b in zip(rates[1], rates[2], strict=True)]
    return {"trials_per_second_1_worker": statistics.median(rates[1]),
            "trials_per_second_2_workers": statistics.median(rates[2]),
            "speedup_2_workers": statistics.median(ratios)}


def fidelity(body: Body, config: TrialConfig, n: int = CONTROLLERS, seed: int = 12345,
             reference: Physics = REFERENCE_PHYSICS, workers: int = 1) -> dict[str, Any]:
    """Spearman correlation of the fitness of ``n`` random controllers: default vs fine.
    Random controllers barely move, so this says little about the gaits learning finds:
    :func:`fidelity_learned` measures those."""
    import numpy as np

    from tol.trial.evaluate import Evaluator  # here: it loads MuJoCo

    params = np.random.default_rng(seed).random((n, Evaluator(body, config).n_params))
    return {**ranking(body, config, params, reference, workers), "seed": seed}


def ranking(body: Body, config: TrialConfig, params: np.ndarray,
            reference: Physics = REFERENCE_PHYSICS, workers: int = 1) -> dict[str, Any]:
    """How these controllers rank under the configured physics against the fine
    reference: Spearman's rho and the largest change of rank between the two."""
    import numpy as np
    from scipy.stats import rankdata, spearmanr  # here: scipy.stats is slow to import

    from tol.trial.evaluate import Evaluator  # here: it loads MuJoCo

    fast = np.array([r.value for r in Evaluator(body, config, threads=workers)
                     .evaluate(params)])
    fine = np.array([r.value for r in Evaluator(body, replace(config, physics=reference),
                                                threads=workers).evaluate(params)])
    return {"spearman": float(spearmanr(fast, fine).statistic), "controllers": len(params),
            "largest_rank_change": int(np.abs(rankdata(fast) - rankdata(fine)).max()),
            "reference": {"timestep": reference.timestep, "integrator": reference.integrator},
            "fitness_default": fast.tolist(), "fitness_reference": fine.tolist()}


def learned_controllers(db: Database, body: Body, per_run: int = PER_RUN) -> np.ndarray:
    """Controllers that walk, spread over the range of fitness: from every finished
    learning run of this body (by its modules) in ``db``, the trials at ``per_run`` evenly
    spaced ranks of its fitness, the best included."""
    import numpy as np
    from sqlalchemy import select

    from tol.db.models import GenomeRecord, LearningRun, Status, TrialRecord
    from tol.genome.io import genome_hash

    with db.session() as s:
        runs = s.scalars(select(LearningRun.id).join(GenomeRecord).where(
            GenomeRecord.hash == genome_hash(body.genome),
            LearningRun.status == Status.DONE)).all()
        picked = []
        for run in runs:
            trials = s.execute(select(TrialRecord.params, TrialRecord.fitness).where(
                TrialRecord.run_id == run, TrialRecord.fitness.is_not(None))
                .order_by(TrialRecord.fitness, TrialRecord.index)).all()
            ranks = np.unique(np.linspace(0, len(trials) - 1, per_run).round().astype(int))
            picked += [trials[i][0] for i in ranks] if trials else []
    return np.unique(np.array(picked, dtype=float), axis=0) if picked else np.empty((0, 0))


def fidelity_learned(body: Body, config: TrialConfig, params: np.ndarray, db: Database,
                     reference: Physics = REFERENCE_PHYSICS, workers: int = 1
                     ) -> dict[str, Any] | None:
    """The ranking of these learned gaits (:func:`learned_controllers` of ``db``) against
    the reference; None for fewer than three."""
    if len(params) < 3:
        return None
    return {**ranking(body, config, params, reference, workers), "database": str(db.url)}


def bench_estimate(bodies: dict[str, Body], config: TrialConfig, reps: int,
                   with_fidelity: bool, learned: dict[str, np.ndarray]) -> str:
    """What ``tol bench`` will do and about how long it takes, before it starts: its trials
    per robot at the time one trial of that robot just took here, and the reference's
    trials at the time one took on the first robot. The throughput and fidelity trials run
    on two threads, counted here as half their time each."""
    from tol.trial.run import seconds_per_trial  # here: it loads MuJoCo

    seconds = {name: seconds_per_trial(body, config) for name, body in bodies.items()}
    first = next(iter(bodies))
    ratio = 0.0
    if with_fidelity:  # one reference trial, set-up included: it is small beside the trial
        ratio = seconds_per_trial(bodies[first], replace(config, physics=REFERENCE_PHYSICS),
                                  warm=False) / seconds[first]
    timed = 1 + 2 * reps  # a warm-up, then each trial and its bare physics
    paired = 2 + PAIRS * BATCH * 1.5  # warm-ups, then a batch on 1 and on 2 threads
    total = 0.0
    for name, t in seconds.items():
        ranked = (CONTROLLERS + len(learned.get(name, ()))) if with_fidelity else 0
        total += t * (timed + paired + ranked * (1 + ratio) / 2)
    ranks = (f", {CONTROLLERS} random controllers{' and the learned gaits' if learned else ''}"
             f" under both physics (a reference trial took {ratio:.1f} times as long)"
             if with_fidelity else "")
    return (f"estimate: about {clock(total)} for {counted(len(bodies), 'robot')}: each "
            f"{reps} timed trials, {PAIRS} pairs of {BATCH} on 1 and 2 workers{ranks}; one "
            f"{config.duration:g}-s trial took {statistics.mean(seconds.values()):.2f} s here "
            "just now")


def run_bench(robots: Sequence[str] = SEED_ROBOTS, config: TrialConfig | None = None,
              with_fidelity: bool = True, reps: int = REPS, learned: str | None = None,
              log: Callable[[str], None] = lambda line: None) -> dict[str, Any]:
    """Everything ``tol bench`` reports, per robot (genome files or shipped names); with
    ``learned`` (a database's URL or file), the ranking of the gaits its learning runs
    found too. ``log`` hears the estimate first, then each robot as it starts, with the
    time left at the pace of those before."""
    from tol.body.layout import build_body  # here: bodies need numpy
    from tol.genome.io import load_genome
    from tol.learn.store import open_results

    if reps < 1:
        raise InputError("--reps must be positive")
    if learned is not None and not with_fidelity:
        raise InputError("--learned measures fidelity: drop --no-fidelity")
    bodies = {body.name: body for body in (build_body(load_genome(r)) for r in robots)}
    db = open_results(learned) if learned is not None else None
    config = config or TrialConfig()
    out: dict[str, Any] = {"machine": machine(), "physics": to_dict(config.physics),
                           "duration": config.duration, "control_hz": config.control_hz,
                           "robots": {}}
    gaits = ({name: learned_controllers(db, body) for name, body in bodies.items()}
             if db is not None else {})
    log(bench_estimate(bodies, config, reps, with_fidelity, gaits))
    start = time.perf_counter()
    for k, (name, body) in enumerate(bodies.items()):
        elapsed = time.perf_counter() - start
        pace = f", about {clock(time_left(k, len(bodies) - k, elapsed))} left" if k else ""
        log(f"bench {k + 1}/{len(bodies)}: {name} ({clock(elapsed)} so far{pace})")
        row = trial_speed(body, config, reps)
        row.update(throughput(body, config))
        if with_fidelity:
            row["fidelity"] = fidelity(body, config, workers=2)
            if db is not None:
                row["fidelity_learned"] = fidelity_learned(body, config, gaits[name], db,
                                                           workers=2)
        out["robots"][name] = row
    return out
