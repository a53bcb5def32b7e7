"""Running a scenario: the learned controller, never retuned, steering towards what it sees.

Each repetition starts the robot(s) a little differently (a few millimetres and degrees,
seeded by the repetition), as the real robots never started twice the same way. A run
ends when the fixed target is reached (core within ``reach`` of it) or at ``duration``.
"""

from __future__ import annotations

import contextlib
import json
import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import mujoco
import numpy as np

from tol.body.layout import Body
from tol.brain.brains import resolve_brain
from tol.brain.registry import DEFAULT_BRAIN
from tol.core.errors import InputError
from tol.scenario.config import Settings
from tol.scenario.props import FixedTarget, Path, add_wheeled_robot, s_curve, standing
from tol.sim.model import add_robot, compile_world
from tol.sim.render import TrialFilm
from tol.sim.world import add_target, new_world
from tol.trial.closed_loop import Mover, OracleSensor, SlowSensor, make_agent, run_closed_loop
from tol.trial.config import TrialConfig
from tol.view.page import write_page
from tol.view.record import Poses

SAMPLE_HZ = 10.0  # stored trajectories


@dataclass
class Robot:
    """A robot that takes part: its body, learned weights (unit cube) and the brain they
    are weights of."""

    body: Body
    weights: np.ndarray
    brain: str = DEFAULT_BRAIN

    def __post_init__(self) -> None:
        n = resolve_brain(self.brain).n_params(self.body)
        if len(self.weights) != n:
            raise InputError(f"{len(self.weights)} weights, but {self.body.name}'s brain takes {n}")


@dataclass
class Repetition:
    """One repetition: sampled trajectories and what they measure."""

    index: int
    times: np.ndarray
    robots: list[np.ndarray]  # per robot: (T, 2)
    target: np.ndarray  # (T, 2) what the first robot follows
    metrics: dict[str, Any] = field(default_factory=dict)


def _sensor(settings: Settings, kind: str, target_body: int, control_hz: float):
    if settings.sensing == "none":
        return None
    if settings.camera_hz is not None:
        every = control_hz / settings.camera_hz
        if abs(every - round(every)) > 1e-9 or round(every) < 1:
            raise InputError(f"camera_hz: {settings.camera_hz:g} does not divide the "
                             f"controller's {control_hz:g} Hz")
        inner = replace(settings, camera_hz=None)
        return SlowSensor(_sensor(inner, kind, target_body, control_hz), round(every))
    if settings.sensing == "oracle":
        return OracleSensor(target_body)
    from tol.vision.sensor import CameraSensor

    w, h = settings.camera_size
    return CameraSensor(kind=kind, width=w, height=h)


def _start(rng: np.random.Generator, settings: Settings, xy: tuple[float, float]):
    dxy, dh = settings.start_noise
    x, y = np.asarray(xy) + rng.normal(0.0, dxy, 2)
    heading = math.pi / 2 + math.radians(rng.normal(0.0, dh))
    return (float(x), float(y)), heading


def run_repetition(settings: Settings, robots: list[Robot], index: int,
                   config: TrialConfig | None = None, video: str | None = None,
                   view: str | None = None) -> Repetition:
    """One repetition of a scenario; ``robots`` = [the robot] or [robot A, robot B].

    With ``video`` the run is filmed from a camera that follows the first robot; with
    ``view`` it is recorded at the controller's rate into a 3-D replay page there
    (:mod:`tol.view`), the target and the second robot included.
    """
    config = replace(config or TrialConfig(), duration=settings.duration)
    rng = np.random.default_rng([settings.seed, index])
    spec = new_world(config.physics)
    followers = robots if settings.scenario == "double" else robots[:1]
    prefixes = ["a/", "b/"][: len(followers)]
    starts = [(0.0, 0.0), (0.0, -(settings.lead + 0.1))]
    for prefix, ctrl, xy in zip(prefixes, followers, starts, strict=False):
        pos, heading = _start(rng, settings, xy)
        add_robot(spec, ctrl.body, prefix=prefix, xy=pos, heading=heading)
    if settings.scenario == "fixed":
        goal = FixedTarget(settings.target, settings.angle, settings.distance)
        path: Path = standing(goal.xy)
        add_target(spec, "target", xy=goal.xy)
        mover_name = "target"
    elif settings.scenario == "moving":
        path = s_curve((0.0, settings.lead), settings.speed, settings.duration / 2)
        mover_name = add_wheeled_robot(spec, "robobo", xy=(0.0, settings.lead))
    else:
        path = s_curve((0.0, settings.lead), settings.speed, settings.duration / 2)
        add_target(spec, "target", xy=(0.0, settings.lead), solid=True)
        mover_name = "target"
    sim = compile_world(spec, [(p, c.body) for p, c in zip(prefixes, followers, strict=False)])
    model = sim.model
    mover_body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, mover_name)
    agents = []
    for i, (handle, ctrl) in enumerate(zip(sim.robots, followers, strict=True)):
        # robot B of "double" follows robot A's core; everyone else follows the target
        watched, kind = (sim.robots[0].root, "robot") if i == 1 else (mover_body, "target")
        agents.append(make_agent(handle, ctrl.body, ctrl.weights,
                                 replace(config, brain=ctrl.brain),
                                 _sensor(settings, kind, watched, config.control_hz)))
    movers = [Mover(mover_body, path)]
    until = None
    if settings.scenario == "fixed":
        target_xy = np.array(path(0.0))
        root = sim.robots[0].root

        def until(data: mujoco.MjData) -> bool:
            return bool(np.linalg.norm(data.xpos[root, :2] - target_xy) <= settings.reach)

    poses = Poses(model) if view is not None else None
    with contextlib.ExitStack() as stack:
        steps: list[Callable[[mujoco.MjData, int], None]] = []
        if video is not None:
            steps.append(stack.enter_context(TrialFilm(
                model, sim.robots[0].root, video, config.control_hz, distance=1.6,
                elevation=-50.0)).capture)
        if poses is not None:
            steps.append(poses.capture)

        def each_step(data: mujoco.MjData, k: int) -> None:
            for capture in steps:
                capture(data, k)

        rec = run_closed_loop(sim, agents, config.steps_per_control, config.control_hz,
                              movers, until=until, on_step=each_step if steps else None,
                              on_start=None if poses is None else poses.capture)
    if poses is not None:
        names = " and ".join(dict.fromkeys(c.body.name for c in followers))
        write_page(view, poses.recording(
            poses.last, f"{names}: the {settings.scenario} scenario, repetition {index}",
            config.control_hz, config.steps_per_control, sim.robots[0].root,
            f"scenario {settings.scenario}"), "[scenario]\n" + "\n".join(
                f"{k} = {json.dumps(v)}" for k, v in settings.to_dict().items()))
    step = max(1, round(config.control_hz / SAMPLE_HZ))
    keep = slice(0, None, step)
    rep = Repetition(index, rec.times[keep], [q[keep, :2].copy() for q in rec.qpos],
                     rec.movers[0][keep].copy())
    rep.metrics = measure(settings, rec.times, [q[:, :2] for q in rec.qpos], rec.movers[0],
                          rec.seen)
    return rep


def measure(settings: Settings, times: np.ndarray, robots: list[np.ndarray],
            target: np.ndarray, seen: list[np.ndarray]) -> dict[str, Any]:
    """Reached or not, time to reach, final distance, mean and maximum following distance."""
    out: dict[str, Any] = {}
    leaders = [target, *robots[:-1]]  # robot B follows robot A
    for i, (xy, lead) in enumerate(zip(robots, leaders, strict=False)):
        d = np.linalg.norm(xy - lead, axis=1)
        tag = "" if i == 0 else "follower_"
        m = {"final_distance": float(d[-1]), "min_distance": float(d.min()),
             "mean_distance": float(d.mean()), "max_distance": float(d.max()),
             "seen_fraction": float(np.mean(seen[i][1:])) if len(seen[i]) > 1 else 0.0}
        if i == 0 and settings.scenario == "fixed":
            reached = d <= settings.reach
            m["reached"] = bool(reached.any())
            m["time_to_reach"] = float(times[np.argmax(reached)]) if reached.any() else None
        out.update({f"{tag}{k}": v for k, v in m.items()})
    out["seconds"] = float(times[-1])
    return out


def summarise(reps: list[Repetition]) -> dict[str, Any]:
    """Means over repetitions (and the success rate for a fixed target)."""
    if not reps:  # every one failed (each said why)
        return {"repetitions": 0}
    keys = reps[0].metrics.keys()
    out: dict[str, Any] = {"repetitions": len(reps)}
    for k in keys:
        values = [r.metrics[k] for r in reps if r.metrics[k] is not None]
        if k == "reached":
            out["reached_fraction"] = float(np.mean(values))
        elif values and isinstance(values[0], float):
            out[f"{k}_mean"] = float(np.mean(values))
            if k in ("max_distance", "follower_max_distance"):
                out[k] = float(np.max(values))
    return out
