"""What happens to a newborn's result, in both kinds of evolution: stored when it
learned, tried again when its learning raised (a dead worker more often), stored as failed
after that; and the progress lines that report it."""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from tol.core.progress import clock, time_left
from tol.db.models import Individual
from tol.evolution.births import Newborn
from tol.evolution.infancy import InfancyResult
from tol.execution.base import WorkerLost

RETRIES = 1  # a newborn whose learning raised is tried once more, then marked failed
# A dead worker (a local one breaks its whole pool: every job in flight fails with it, the
# culprit and its innocent neighbours alike) or a lost Ray node gets more chances.
LOST_RETRIES = 3


Store = Callable[[Newborn, InfancyResult | None, str | None], Individual]


def settle(n: Newborn, result: InfancyResult | BaseException, attempts: Counter,
           store: Store, log: Callable[[str], None], note: str = "") -> Individual | None:
    """Store a newborn's result, or its failure once it has no tries left; None when it
    is to be tried again. ``note`` ends the learned line (an arrival's order, say)."""
    if isinstance(result, InfancyResult):
        ind = store(n, result, None)
        log(f"  {n.key}: fitness {result.outcome.best_fitness:.3f} ({n.origin}, "
            f"{n.genome.number_of_nodes()} modules, {result.outcome.wall_seconds:.0f} s"
            f"{note})")
        return ind
    if retry_allowed(attempts, n.key, result):
        log(f"  {n.key}: learning failed ({type(result).__name__}: {result}); retrying")
        return None
    reason = f"{type(result).__name__}: {result}"
    ind = store(n, None, reason)
    log(f"  {n.key}: failed ({reason})")
    return ind


def retry_allowed(attempts: Counter, key: str, error: BaseException) -> bool:
    """Whether a newborn whose learning ended in ``error`` gets another try (counted)."""
    if attempts[key] >= (LOST_RETRIES if isinstance(error, WorkerLost) else RETRIES):
        return False
    attempts[key] += 1
    return True


def describe(generation: int, pop: list[Individual], seconds: float) -> str:
    f = np.array([p.fitness for p in pop], dtype=float)
    bodies = len({p.genome_id for p in pop})
    return (f"generation {generation}: {len(pop)} alive, best {f.max():.3f}, mean "
            f"{f.mean():.3f}, median {np.median(f):.3f}, {bodies} distinct bodies "
            f"({seconds:.0f} s)")


@dataclass
class Pace:
    """How far an experiment is and how fast it goes: newborns learned out of all it will
    make, trials per second in this process, and the time left at that pace."""

    total: int
    trials_each: int
    done: int = 0
    learned_here: int = 0
    start: float = field(default_factory=time.perf_counter)

    def add(self, stored: int, learned: int) -> None:
        self.done += stored
        self.learned_here += learned

    def text(self) -> str:
        elapsed = time.perf_counter() - self.start
        rate = self.learned_here / elapsed if elapsed > 0 else 0.0
        left = time_left(self.learned_here, self.total - self.done, elapsed)
        return (f"{self.done}/{self.total} newborns, {rate * self.trials_each:.1f} trials/s, "
                f"about {clock(left)} left")


