"""A trial filmed: the closed-loop run of one controller, recorded from a camera that
follows the robot (``tol render``, the report's gait video)."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from tol.body.layout import Body
from tol.core.progress import Progress
from tol.sim.model import build_model
from tol.sim.render import VIDEO_SIZE, TrialFilm, check_strip, render_picture
from tol.trial.closed_loop import make_agent, run_closed_loop
from tol.trial.config import TrialConfig, WorldConfig


def film_trial(body: Body, params: np.ndarray, config: TrialConfig, path: str | Path,
               width: int = VIDEO_SIZE[0], height: int = VIDEO_SIZE[1],
               world: WorldConfig | None = None, strip: int | None = None,
               progress: Progress | None = None) -> int:
    """Write the video of one trial in its world (one frame per controller step), or with
    ``strip`` a PNG of that many frames at even moments from the first step to the last
    (the gait in one picture); returns the frames written. ``progress`` counts the
    controller steps (a minute of trial is minutes of filming)."""
    if strip is not None:
        check_strip(strip)
    sim = build_model(body, config.physics, world)
    agent = make_agent(sim.robot, body, params, config)
    n = config.n_controls
    keep = None if strip is None else \
        frozenset(np.linspace(0, n - 1, min(strip, n)).round().astype(int).tolist())
    with TrialFilm(sim.model, sim.robot.root, path, config.control_hz, width,
                   height, keep=keep) as film:
        def step(data: mujoco.MjData, k: int) -> None:
            film.capture(data, k)
            if progress is not None:
                progress.update(k + 1)

        run_closed_loop(sim, [agent], config.steps_per_control, config.control_hz,
                        on_step=step)
        if progress is not None:
            progress.close()
    return n if keep is None else len(keep)


def picture_body(body: Body, path: str | Path, width: int, height: int,
                 world: WorldConfig | None = None) -> Path:
    """A still picture of a body at rest, on the ground of ``world``."""
    sim = build_model(body, world=world)
    data = mujoco.MjData(sim.model)
    return render_picture(sim.model, data, sim.robot.root, path, width, height)
