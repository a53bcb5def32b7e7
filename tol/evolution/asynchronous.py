"""Asynchronous (steady-state) evolution: no worker waits for a generation to end.

After generation 0, a child is conceived whenever a worker frees up, from the population
as it stands, and its result joins the population as soon as it comes back: the best
``population.size`` of the population and the newcomer stay. Births are numbered in
blocks of ``population.offspring`` (birth ``b`` is ``g{b // offspring + 1}-i{b %
offspring}``, so keys, random streams, summaries and lineages read as in generational
evolution); the population is recorded after every block.

Every conception is stored before its learning starts, and every result with its order
of arrival, so a resumed run replays the arrivals since the last block onto that block's
population, learns the conceived newborns again and conceives on from there: no newborn is
lost or made twice. With one worker the run is deterministic; with more, which population
a child is conceived from depends on which results came back first.
"""

from __future__ import annotations

import time
from collections import Counter, deque
from collections.abc import Callable, Iterator
from functools import partial

from sqlalchemy import select

from tol.db.models import Individual, Status
from tol.db.session import Database
from tol.evolution.births import Newborn, conceive, job_of, newborn_of
from tol.evolution.experiment import ExperimentConfig
from tol.evolution.infancy import InfancyJob, InfancyResult
from tol.evolution.results import Pace, describe, settle
from tol.evolution.selection import birth_order, rank_key
from tol.evolution.store import (
    best_trials,
    population_of,
    record_generation,
    store_arrival,
    store_conceived,
)
from tol.execution.base import Executor


def stored_births(db: Database, exp_id: int) -> list[Individual]:
    """Every newborn after generation 0, in birth order."""
    with db.session() as s:
        rows = s.scalars(select(Individual).where(Individual.experiment_id == exp_id,
                                                  Individual.born > 0)).all()
        for r in rows:
            _ = r.genome
    return sorted(rows, key=birth_order)


def evolve_asynchronously(exp: ExperimentConfig, db: Database, exp_id: int, last: int,
                          executor: Executor, log: Callable[[str], None],
                          learner: Callable[[InfancyJob], InfancyResult], pace: Pace,
                          failures: Counter) -> None:
    """Run the births after block ``last`` (0: generation 0 only) to the experiment's end."""
    per_block = exp.population.offspring
    total = exp.generations * per_block
    pop, _ = population_of(db, exp_id, last)
    dead: list[int] = []  # left the population since the last recorded block
    block_start = time.perf_counter()

    def join(ind: Individual) -> None:
        """A result joins the population (a failed newborn dies at once); a block ends
        after every ``per_block`` arrivals."""
        nonlocal pop, last, block_start
        contenders = pop + ([ind] if ind.fitness is not None else [])
        keep = sorted(contenders, key=rank_key, reverse=True)[: exp.population.size]
        kept = {p.id for p in keep}
        dead.extend(p.id for p in contenders if p.id not in kept)
        pop = keep
        block = (ind.arrival + 1) // per_block
        if (ind.arrival + 1) % per_block == 0 and block > last:
            record_generation(db, exp_id, block, [p.id for p in pop], dead)
            dead.clear()
            last = block
            log(f"{describe(block, pop, time.perf_counter() - block_start)} (births "
                f"{(block - 1) * per_block}-{block * per_block - 1}); {pace.text()}")
            block_start = time.perf_counter()

    births = stored_births(db, exp_id)
    arrived = sorted((b for b in births if b.arrival is not None), key=lambda b: b.arrival)
    arrivals = len(arrived)
    pace.add(arrivals - last * per_block, 0)
    for ind in arrived:
        if ind.arrival >= last * per_block:  # came back after the last recorded block
            join(ind)
    queue = deque(newborn_of(exp, b) for b in births if b.status == Status.CONCEIVED)
    conceived = len(births)
    if queue or conceived < total:
        log(f"asynchronous births {arrivals}-{total - 1} ({len(queue)} conceived before), "
            f"{executor.workers} at a time")

    def jobs(sent: list[tuple[Newborn, InfancyJob]]) -> Iterator[InfancyJob]:
        """The next job when a worker frees up: a retry or a stored conception first,
        else a child conceived now from the population as it stands."""
        nonlocal conceived
        while True:
            if queue:
                n = queue.popleft()
            elif conceived < total:
                n = conceive(exp, pop, conceived // per_block + 1, conceived % per_block,
                             failures, partial(best_trials, db))
                store_conceived(db, exp_id, n)
                conceived += 1
            else:
                return
            sent.append((n, job_of(exp, n)))
            yield sent[-1][1]

    attempts: Counter = Counter()
    while queue or conceived < total:
        sent: list[tuple[Newborn, InfancyJob]] = []
        for i, result in executor.map_unordered(learner, jobs(sent)):
            n, cfg = sent[i][0], sent[i][1].learn
            ind = settle(n, result, attempts, lambda n, r, failure, cfg=cfg, k=arrivals:
                         store_arrival(db, exp_id, n, r, cfg, k, failure=failure), log,
                         note=f", arrival {arrivals}")
            if ind is None:
                queue.append(n)
                continue
            arrivals += 1
            pace.add(1, 1)
            join(ind)
