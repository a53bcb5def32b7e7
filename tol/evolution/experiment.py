"""Experiment files: a TOML description of an evolution run, checked before anything runs.

    name = "quick"          seed = 1        generations = 5     workers = 0 (all cores)
    [population]  size, offspring, initial (seed genomes), random_modules = [min, max]
    [selection]   tournament, survivors = "generational" | "steady-state", elitism
    [reproduction] crossover, max_modules; [reproduction.mutation] add, remove,
                  orientation, swap
    [learning]    algorithm, budget, switch_after, duration, inherit
    [world]       target_angle

Generation 0 is the initial population; ``generations`` more follow it. With
"generational" survivors the best ``elitism`` parents stay and offspring fill the rest;
"steady-state" keeps the best ``size`` of parents and offspring together (mu + lambda).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from tol.body.layout import build_body
from tol.config import check, check_seed, load_toml, positive
from tol.errors import InputError
from tol.evolution.reproduction import Rates
from tol.genome.io import find_genome, load_genome
from tol.genome.modules import DEFAULT_MAX_MODULES
from tol.learn.bea import BEAConfig
from tol.learn.loop import ALGORITHMS, LearnConfig
from tol.trial.config import TrialConfig

SCHEMA: dict[str, Any] = {
    "name": str, "seed": int, "generations": int, "workers": int, "db": str,
    "population": {"size": int, "offspring": int, "initial": list, "random_modules": list},
    "selection": {"tournament": int, "survivors": str, "elitism": int},
    "reproduction": {"crossover": float, "max_modules": int,
                     "mutation": {"add": float, "remove": float, "orientation": float,
                                  "swap": float}},
    "learning": {"algorithm": str, "budget": int, "switch_after": int, "duration": float,
                 "inherit": bool},
    "world": {"target_angle": float},
}


@dataclass(frozen=True)
class Experiment:
    name: str = "experiment"
    seed: int = 0
    generations: int = 5
    workers: int = 0  # 0: one per core
    db: str = ""  # empty: database/<name>.db
    size: int = 8
    offspring: int = 8
    initial: tuple[str, ...] = ("spider9", "gecko7", "babyA")
    random_modules: tuple[int, int] = (6, 16)
    tournament: int = 2
    survivors: str = "generational"
    elitism: int = 1
    rates: Rates = field(default_factory=Rates)
    algorithm: str = "bea"
    budget: int = 100
    switch_after: int = 30
    duration: float = 30.0
    inherit: bool = True
    target_angle: float = 0.0

    @property
    def database(self) -> str:
        return self.db or f"database/{self.name}.db"

    def learn_config(self, seed: int) -> LearnConfig:
        return LearnConfig(self.algorithm, self.budget, seed,
                           TrialConfig(duration=self.duration, gamma_deg=self.target_angle),
                           BEAConfig(switch_after=self.switch_after))

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["initial"] = list(self.initial)
        d["random_modules"] = list(self.random_modules)
        return d

    def with_overrides(self, **changes: Any) -> Experiment:
        exp = replace(self, **{k: v for k, v in changes.items() if v is not None})
        exp.check()
        return exp

    def check(self) -> None:
        for key in ("size", "offspring", "budget", "duration", "tournament"):
            positive(key if key != "size" else "population.size", getattr(self, key))
        positive("generations", self.generations, allow_zero=True)
        check_seed("seed", self.seed)
        positive("learning.switch_after", self.switch_after)
        if not math.isfinite(self.target_angle):
            raise InputError(f"world.target_angle must be a number, got {self.target_angle}")
        if not 1 <= self.rates.max_modules <= DEFAULT_MAX_MODULES:
            raise InputError(f"reproduction.max_modules must be from 1 to "
                             f"{DEFAULT_MAX_MODULES}, got {self.rates.max_modules}")
        positive("workers", self.workers, allow_zero=True)
        if self.survivors not in ("generational", "steady-state"):
            raise InputError(f"selection.survivors: {self.survivors!r} is not 'generational' "
                             "or 'steady-state'")
        if self.survivors == "generational" and self.elitism + self.offspring < self.size:
            raise InputError("selection: elitism + population.offspring must reach "
                             "population.size with generational survivors")
        if not 0 <= self.elitism <= self.size:
            raise InputError("selection.elitism must be between 0 and population.size")
        if self.algorithm not in ALGORITHMS:
            raise InputError(f"learning.algorithm: unknown algorithm {self.algorithm!r}")
        if len(self.initial) > self.size:
            raise InputError("population.initial lists more genomes than population.size")
        lo, hi = self.random_modules
        if not 1 <= lo <= hi <= self.rates.max_modules:
            raise InputError("population.random_modules must be [min, max] with "
                             "1 <= min <= max <= reproduction.max_modules")
        for name in ("crossover", "add", "remove", "orientation", "swap"):
            p = getattr(self.rates, name)
            if not 0.0 <= p <= 1.0:
                raise InputError(f"reproduction rate {name} = {p} is not a probability")
        for g in self.initial:
            try:
                build_body(load_genome(find_genome(g)))
            except InputError as e:
                raise InputError(f"population.initial: seed genome {g!r}: {e}") from None


def load_experiment(path: str | Path) -> Experiment:
    """Read and check an experiment file; every problem names its key."""
    data = check(load_toml(path), SCHEMA)
    pop, sel = data.get("population", {}), data.get("selection", {})
    rep, lrn = data.get("reproduction", {}), data.get("learning", {})
    mut = rep.get("mutation", {})
    base = Experiment()
    rm = pop.get("random_modules", list(base.random_modules))
    if len(rm) != 2 or not all(isinstance(v, int) and not isinstance(v, bool) for v in rm):
        raise InputError("population.random_modules: expected [min, max] integers")
    initial = pop.get("initial", list(base.initial))
    if not all(isinstance(v, str) for v in initial):
        raise InputError("population.initial: expected a list of genome names or files")
    rates = Rates(crossover=float(rep.get("crossover", base.rates.crossover)),
                  max_modules=rep.get("max_modules", base.rates.max_modules),
                  **{k: float(mut.get(k, getattr(base.rates, k)))
                     for k in ("add", "remove", "orientation", "swap")})
    exp = Experiment(
        name=data.get("name", Path(path).stem), seed=data.get("seed", base.seed),
        generations=data.get("generations", base.generations),
        workers=data.get("workers", base.workers), db=data.get("db", ""),
        size=pop.get("size", base.size), offspring=pop.get("offspring", base.offspring),
        initial=tuple(initial), random_modules=(rm[0], rm[1]),
        tournament=sel.get("tournament", base.tournament),
        survivors=sel.get("survivors", base.survivors),
        elitism=sel.get("elitism", base.elitism), rates=rates,
        algorithm=lrn.get("algorithm", base.algorithm), budget=lrn.get("budget", base.budget),
        switch_after=lrn.get("switch_after", base.switch_after),
        duration=float(lrn.get("duration", base.duration)),
        inherit=lrn.get("inherit", base.inherit),
        target_angle=float(data.get("world", {}).get("target_angle", base.target_angle)))
    exp.check()
    return exp


def experiment_from_dict(d: dict[str, Any]) -> Experiment:
    d = dict(d)
    d["rates"] = Rates(**d["rates"])
    d["initial"] = tuple(d["initial"])
    d["random_modules"] = tuple(d["random_modules"])
    return Experiment(**d)
