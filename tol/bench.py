"""Measurements behind ``tol bench``: trial speed, its overhead over bare physics,
parallel throughput, and the fidelity of the default physics against a fine reference.
"""

from __future__ import annotations

import os
import platform
import statistics
import time
from dataclasses import replace
from typing import Any

import numpy as np

from tol.body.layout import Body
from tol.config import to_dict
from tol.sim.physics import REFERENCE_PHYSICS, Physics
from tol.trial.config import TrialConfig


def machine() -> dict[str, Any]:
    """What the figures were measured on."""
    import mujoco

    cpu = platform.processor() or "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            names = [line.split(":", 1)[1].strip() for line in f if line.startswith("model name")]
        cpu = names[0] if names else cpu
    except OSError:
        pass
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(),
            "mujoco": mujoco.__version__, "system": platform.platform()}


REPS = 9  # trials timed per robot; the median is reported


def trial_speed(body: Body, config: TrialConfig, reps: int = REPS,
                seed: int = 0) -> dict[str, float]:
    """Median wall time of one trial on one core, and what the physics in it costs.

    The overhead is measured inside each trial (the C rollout against everything else:
    the CPG, the control expansion, the trajectory and fitness), so the machine's noise
    cancels out. As a cross-check, the same controls are also stepped on their own by
    ``mujoco.rollout`` (bare physics, nothing else), interleaved with the trials.
    """
    import mujoco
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


def throughput(body: Body, config: TrialConfig, batch: int = 16, pairs: int = 5,
               seed: int = 1) -> dict[str, float]:
    """Trials per second with 1 and 2 worker threads, and the speedup.

    The two are timed back to back, ``pairs`` times, and the speedup is the median of
    the paired ratios: on a shared virtual machine a single pair can be off by 20 %.
    """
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


def fidelity(body: Body, config: TrialConfig, n: int = 20, seed: int = 12345,
             reference: Physics = REFERENCE_PHYSICS, workers: int = 1) -> dict[str, Any]:
    """Spearman correlation of the fitness of ``n`` random controllers: default vs fine."""
    from tol.trial.evaluate import Evaluator  # here: it loads MuJoCo
    ev = Evaluator(body, config, threads=workers)
    params = np.random.default_rng(seed).random((n, ev.n_params))
    fast = np.array([r.value for r in ev.evaluate(params)])
    ref_ev = Evaluator(body, replace(config, physics=reference), threads=workers)
    fine = np.array([r.value for r in ref_ev.evaluate(params)])
    from scipy.stats import spearmanr  # here: scipy.stats takes most of a second to import

    rho = float(spearmanr(fast, fine).statistic)
    return {"spearman": rho, "controllers": n, "seed": seed,
            "reference": {"timestep": reference.timestep, "integrator": reference.integrator},
            "fitness_default": fast.tolist(), "fitness_reference": fine.tolist()}


def run_bench(bodies: dict[str, Body], config: TrialConfig | None = None,
              with_fidelity: bool = True, reps: int = REPS) -> dict[str, Any]:
    """Everything ``tol bench`` reports, per robot."""
    config = config or TrialConfig()
    out: dict[str, Any] = {"machine": machine(), "physics": to_dict(config.physics),
                           "duration": config.duration, "control_hz": config.control_hz,
                           "robots": {}}
    for name, body in bodies.items():
        row = trial_speed(body, config, reps)
        row.update(throughput(body, config))
        if with_fidelity:
            row["fidelity"] = fidelity(body, config, workers=2)
        out["robots"][name] = row
    return out
