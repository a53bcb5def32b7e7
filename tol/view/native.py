"""The trial live in MuJoCo's own viewer (``mujoco.viewer``), where there is a display.

The viewer steps the same model with the same per-step servo targets as the C rollout
that was scored, in real time; the time, the fitness so far (the task scoring the trial
up to that moment, computed once up front) and the replayed and stored fitness are shown
in its corner; ``R`` starts the trial again; closing the window ends the command.
"""

from __future__ import annotations

import os
import threading
import time

import mujoco
import numpy as np

from tol.core.errors import InputError
from tol.trial.evaluate import STATE, Evaluator
from tol.view.record import running_fitness
from tol.view.stored import Watched

RESTART_KEY = ord("R")  # GLFW's key code for R
FRAME_SECONDS = 1 / 60  # how often the window is redrawn
CLOSE_SECONDS = 10.0  # the longest the viewer's thread is waited for once closed


def has_display() -> bool:
    """Whether a window can be opened here: an X11 or Wayland display is named."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def watch_live(watched: Watched) -> float:
    """Run the trial in MuJoCo's viewer until its window is closed; returns the replayed
    fitness. One line if the viewer cannot open (no display, no GL)."""
    try:
        from mujoco import viewer as mujoco_viewer
    except Exception as e:  # glfw or its library missing: the viewer's own concern
        raise InputError(f"MuJoCo's viewer cannot load here ({type(e).__name__}: {e}); "
                         "write a page to open in a browser instead (--html OUT.html)") from None
    evaluator = Evaluator(watched.body, watched.run.learning.trial, world=watched.run.world)
    replayed = evaluator.replay(watched.params)
    running = running_fitness(evaluator, replayed)
    scene, spc = replayed.scene, watched.run.learning.trial.steps_per_control
    model = scene.sim.model
    data = mujoco.MjData(model)
    controls = np.repeat(evaluator.controls(watched.params[None, :]), spc, axis=1)[0]
    dt, replay = float(model.opt.timestep), replayed.result
    restart = [True]

    def on_key(key: int) -> None:
        if key == RESTART_KEY:
            restart[0] = True

    before = set(threading.enumerate())
    try:
        viewer = mujoco_viewer.launch_passive(model, data, key_callback=on_key,
                                              show_left_ui=False, show_right_ui=False)
    except Exception as e:  # no display, or GL refused: one line
        raise InputError(f"MuJoCo's viewer cannot open a window here ({type(e).__name__}: "
                         f"{e}); write a page to open in a browser instead (--html OUT.html)"
                         ) from None
    window = set(threading.enumerate()) - before  # the viewer's own thread
    times = np.array([t for t, _ in running])
    try:
        with viewer:
            viewer.cam.trackbodyid = scene.sim.robot.root
            viewer.cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
            viewer.cam.distance = 1.4
            step, start = 0, time.perf_counter()
            while viewer.is_running():
                if restart[0]:
                    with viewer.lock():
                        mujoco.mj_setState(model, data, scene.initial, STATE)
                        mujoco.mj_forward(model, data)
                    step, start, restart[0] = 0, time.perf_counter(), False
                due = min(len(controls), int((time.perf_counter() - start) / dt))
                with viewer.lock():
                    while step < due:
                        data.ctrl[:] = controls[step]
                        mujoco.mj_step(model, data)
                        step += 1
                so_far = running[int(np.searchsorted(times, data.time, "right")) - 1][1] \
                    if len(times) and data.time >= times[0] else None
                viewer.set_texts((mujoco.mjtFontScale.mjFONTSCALE_150,
                                  mujoco.mjtGridPos.mjGRID_TOPLEFT,
                                  f"{watched.name}\ntime\nfitness so far\nreplayed\nstored\n"
                                  "R: start again",
                                  f"\n{data.time:.2f} s\n{_shown(so_far)}\n"
                                  f"{_shown(None if replay.failed else replay.value)}\n"
                                  f"{_shown(watched.stored)}\n"))
                viewer.sync()
                time.sleep(FRAME_SECONDS)
    finally:  # closed (by `with`): its window, or a stop (Ctrl-C, SIGTERM)
        for thread in window:  # a process that ends while it draws dies of a segfault
            thread.join(timeout=CLOSE_SECONDS)
    return replay.value


def _shown(value: float | None) -> str:
    return "-" if value is None else f"{value:.4f}"
