"""The ``[learning]`` table and what a stored learning run is made of.

A learning run's outcome is decided by the learning settings, the world it learns in and
its seed, nothing else: :class:`RunConfig` holds exactly those, is stored with the run
(as plain data) and is all a worker needs besides the body.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any, ClassVar

from tol.core.errors import InputError
from tol.core.provenance import check_same, source_from
from tol.core.registry import USER_NAME, is_user_name
from tol.core.settings import (
    MAX_SEED,
    ConfigError,
    Node,
    fill_absent,
    setting,
    tables_after,
    today_names,
)
from tol.genome.kinds import BodyConfig, kind_sources
from tol.learn.base import LEARNERS, MAX_BUDGET
from tol.trial.config import TrialConfig, WorldConfig


@tables_after("trial", ((name, node, about)
                        for name, (node, about) in LEARNERS.tables().items()))
class LearningConfig(Node):
    """Infancy: how a body learns its controller. Besides these keys, one table per
    built-in learner (``[learning.bo]``, ...), derived from the learner registry: a new
    learner's settings appear here, in ``tol config``, in ``--set`` and in the settings
    reference without a line written."""

    RENAMED: ClassVar[dict[str, str]] = {"algorithm": "learner"}  # old name -> new

    learner: str = setting("bea", f"the learner: {', '.join(map(repr, LEARNERS.names()))} "
                           "or 'module:Class' for your own")
    budget: int = setting(1500, "evaluations (trials) per learning run", low=1, high=MAX_BUDGET)
    trial: TrialConfig = setting(TrialConfig, "each evaluation")
    options: dict[str, Any] = setting(dict, "a learner of your own: the keyword arguments "
                                      "it is built with; or one table per learner of your "
                                      "own, [learning.options.\"module:Class\"], as a "
                                      "comparison of several needs")

    def check(self) -> None:
        try:
            LEARNERS.check(self.learner)
        except InputError as e:
            raise ConfigError("learner", str(e)) from None
        if self.options and not self.per_learner and not is_user_name(self.learner):
            raise ConfigError("options", f"only for a learner of your own (module:Class), not "
                              f"{self.learner!r}; a comparison gives each of yours a table "
                              "of its own: [learning.options.\"module:Class\"]")

    @property
    def per_learner(self) -> bool:
        """Whether ``options`` holds one table per learner of the user's (by name)."""
        return bool(self.options) and all(
            USER_NAME.match(k) and isinstance(v, dict) for k, v in self.options.items())

    def own_options(self) -> dict[str, Any]:
        """The keyword arguments the run's learner is built with: the ``[learning.options]``
        table, or the learner's own table in a per-learner one (none if it has none)."""
        if self.per_learner:
            return dict(self.options.get(self.learner, {}))
        return dict(self.options)

    def tables(self) -> dict[str, Node]:
        """Every built-in learner's table (``[learning.bo]``, ...), by the learner's name."""
        return {name: getattr(self, name) for name in LEARNERS.names()}


@dataclass(frozen=True)
class RunConfig(Node):
    """Everything that decides a learning run's outcome (stored with the run)."""

    learning: LearningConfig = setting(LearningConfig, "the learner and its trials")
    world: WorldConfig = setting(WorldConfig, "the task")
    seed: int = setting(0, "the run's random seed", low=0, high=MAX_SEED)
    body: BodyConfig = setting(BodyConfig, "module kinds of your own")

    def check(self) -> None:
        # what only an experiment's generations can use: refused, not silently ignored
        if self.world.changes:
            raise ConfigError("world.changes", "a learning run has one world; only an "
                              "experiment (tol evolve) changes it by generation")
        if self.world.resample == "newborn":
            raise ConfigError("world.resample", "'newborn' draws a terrain per newborn of an "
                              "experiment (tol evolve); a learning run takes 'never' or "
                              "'trial'")

    def sources(self) -> dict[str, dict[str, Any]]:
        """The code of the run's learner, task, terrain and module kinds (names; file and
        hash for user code), resolved now: stored with the run."""
        return sources_of(self.learning, self.world, self.body)


def sources_of(learning: LearningConfig, world: WorldConfig, body: BodyConfig
               ) -> dict[str, dict[str, Any]]:
    """The code of a learner, of the brain it learns, of its world (:func:`world_sources`)
    and of the module kinds of the user's, as stored."""
    from tol.learn.registry import resolve  # here: resolving loads the parts' code

    return {"learner": resolve(learning.learner).source.to_dict(),
            **trial_sources(learning.trial, world), **kind_sources(body)}


def trial_sources(trial: TrialConfig, world: WorldConfig) -> dict[str, dict[str, Any]]:
    """The code a trial runs, and so all a replay needs (it runs no learner): the brain,
    and the world's task and terrain (:func:`world_sources`)."""
    from tol.brain.brains import resolve_brain  # here: resolving loads the parts' code

    return {"brain": resolve_brain(trial.brain).source.to_dict(), **world_sources(world)}


def world_sources(world: WorldConfig) -> dict[str, dict[str, Any]]:
    """The code of a world's task and terrain (one line if either is missing), and that of
    every later world of a schedule (``terrain, generation 3``) whose task or terrain
    differs from the first world's, so the scheduled code is recorded and checked too. A
    replay needs only these: it runs no learner."""
    from tol.sim.world import resolve_terrain  # here: resolving loads the parts' code
    from tol.trial.task import resolve_task

    out = {"task": resolve_task(world.task).source.to_dict(),
           "terrain": resolve_terrain(world.terrain).source.to_dict()}
    for change in sorted(world.changes, key=lambda c: c["generation"]):
        g = change["generation"]
        later = world.at(g)
        for part, name, find in (("task", later.task, resolve_task),
                                 ("terrain", later.terrain, resolve_terrain)):
            if name != getattr(world, part):
                out[f"{part}, generation {g}"] = find(name).source.to_dict()
    return out


def check_sources(stored: dict[str, Any] | None, now: dict[str, dict[str, Any]],
                  what: str) -> bool:
    """A resume or replay runs the code that made the run (user code by its hash); True
    if code changed and the change was accepted
    (:func:`tol.core.provenance.accepting_changed_code`)."""
    changed = [check_same((stored or {}).get(part), source_from(source), what)
               for part, source in now.items()]
    return any(changed)


def accepted_sources(stored: dict[str, Any] | None, now: dict[str, dict[str, Any]]
                     ) -> dict[str, Any]:
    """The sources to store once a change of code was accepted: the code now, with every
    earlier record kept under ``replaced`` (oldest first), so the record shows both."""
    old = dict(stored or {})
    earlier = old.pop("replaced", [])
    return {**now, "replaced": [*earlier, old]}



# Settings added since runs were first stored -> the value that does what runs did then.
IMPLIED = {"learning.ea.survivors": "comma"}


def upgrade_stored(stored: dict[str, Any]) -> dict[str, Any]:
    """A run's stored configuration as today's tree reads it, so that runs stored by an
    older tol resume (and replay files it wrote are read): renamed keys take their new
    names (``learning.algorithm`` is ``learning.learner``), the flat layout from before the
    configuration tree is rewritten (``trial.gamma_deg`` became ``world.target_angle``,
    ``bea.bo``/``bea.ea`` moved up, ``bo.n_init`` became ``initial_samples``, a ``kappa``
    of null became ``"limbo"``), and a setting added since gets the value that does what
    the run did then, not today's default (``ea.survivors``: the ES was ``"comma"`` before
    the setting existed)."""
    d = copy.deepcopy(stored)
    if "learning" not in d:
        trial = dict(d.get("trial", {}))
        angle = trial.pop("gamma_deg", 0.0)
        bea = dict(d.get("bea", {}))
        bo, ea = dict(bea.pop("bo", {})), dict(bea.pop("ea", {}))
        if "n_init" in bo:
            bo["initial_samples"] = bo.pop("n_init")
        if "kappa" in bo and bo["kappa"] is None:
            bo["kappa"] = "limbo"
        d = {"learning": {"learner": d.get("algorithm", "bea"), "budget": d.get("budget"),
                          "trial": trial, "bo": bo, "ea": ea, "bea": bea},
             "world": {"target_angle": angle}, "seed": d.get("seed", 0)}
    return fill_absent(today_names(RunConfig, d), IMPLIED)

