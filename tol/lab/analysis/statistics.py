"""Which differences between arms are real: rank tests and effect sizes.

Evolutionary-computation results are few runs of skewed distributions, so the tests are
rank tests: the Mann-Whitney U test between independent runs, the Wilcoxon signed-rank
test where runs are paired (by seed), both two-sided (scipy.stats), and the
Vargha-Delaney A12 effect size: the probability that a run of the first arm beats a run
of the second, ties counted half (0.5: no effect; by Vargha and Delaney's thresholds
0.56, 0.64 and 0.71 mark small, medium and large effects either way). With three runs an
arm the smallest two-sided Mann-Whitney p is 0.1: three seeds cannot reach 0.05, however
large the effect, and the tables say so rather than hide it.
"""

from __future__ import annotations

import math
from itertools import combinations
from typing import Any

import numpy as np

from tol.lab.analysis import ALPHA, POWER

EFFECTS = ((0.71, "large"), (0.64, "medium"), (0.56, "small"))  # |A12 - 0.5| + 0.5 thresholds
SD = "sd (n-1)"  # how the tables name the spread they show: the sample standard deviation


def sample_sd(values: Any) -> float:
    """The sample standard deviation (n - 1 in the denominator) of the finite values, NaN
    with fewer than two: the tables' ``sd (n-1)``. The population sd (ddof 0) is 18 %
    smaller at three seeds, and no reader of a table of runs expects it."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    return float(np.std(v, ddof=1)) if len(v) > 1 else float("nan")


def a12(x: list[float], y: list[float]) -> float:
    """Vargha-Delaney A12: P(X > Y) + P(X = Y) / 2 over all pairs of runs."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    greater = (x[:, None] > y[None, :]).sum()
    equal = (x[:, None] == y[None, :]).sum()
    return float((greater + 0.5 * equal) / (len(x) * len(y)))


def effect(a: float) -> str:
    """Vargha and Delaney's words for an A12 (either direction)."""
    size = max(a, 1.0 - a)
    return next((word for limit, word in EFFECTS if size >= limit), "negligible")


BOOTSTRAP = 2000  # resamples of the A12 interval
LEVEL = 0.95  # of every interval the tables show


def a12_interval(x: list[float], y: list[float], seed: int = 0) -> tuple[float, float]:
    """A percentile bootstrap interval of A12 (each arm's runs resampled apart; a fixed
    seed, so a table is the same every time it is made)."""
    rng = np.random.default_rng([seed, len(x), len(y)])
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    xs = x[rng.integers(0, len(x), (BOOTSTRAP, len(x)))]
    ys = y[rng.integers(0, len(y), (BOOTSTRAP, len(y)))]
    greater = (xs[:, :, None] > ys[:, None, :]).mean(axis=(1, 2))
    equal = (xs[:, :, None] == ys[:, None, :]).mean(axis=(1, 2))
    low, high = np.quantile(greater + 0.5 * equal, [(1 - LEVEL) / 2, (1 + LEVEL) / 2])
    return float(low), float(high)


def holm(pvalues: list[float]) -> list[float]:
    """Holm's step-down correction of a family of p values (same order as given)."""
    order = np.argsort(pvalues, kind="stable")
    adjusted, running = [0.0] * len(pvalues), 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (len(pvalues) - rank) * pvalues[i]))
        adjusted[i] = running
    return adjusted


def coinciding(values: list[float]) -> int:
    """How many runs of an arm end on a value another of its runs also ends on: runs that
    coincide (the same trials, say) count as one seed, not several."""
    _, counts = np.unique(np.asarray(values, dtype=float), return_counts=True)
    return int(counts[counts > 1].sum())


def pairwise(samples: dict[str, list[float]], paired: bool = False) -> list[dict[str, Any]]:
    """For each pair of arms (in order): the runs per arm and how many coincide, medians,
    A12 with its word and bootstrap interval, the Mann-Whitney U test's U and p, Holm's
    correction of those p over the pairs, and with ``paired`` (runs in the same order,
    by seed) the Wilcoxon signed-rank test's p."""
    from scipy.stats import mannwhitneyu, wilcoxon  # here: scipy.stats is slow to import

    rows = []
    for a, b in combinations(samples, 2):
        x, y = samples[a], samples[b]
        if not x or not y:
            continue
        u = mannwhitneyu(x, y, alternative="two-sided")
        low, high = a12_interval(x, y)
        row = {"a": a, "b": b, "n_a": len(x), "n_b": len(y),
               "coinciding_a": coinciding(x), "coinciding_b": coinciding(y),
               "median_a": float(np.median(x)), "median_b": float(np.median(y)),
               "a12": a12(x, y), "a12_low": low, "a12_high": high, "u": float(u.statistic),
               "p_mannwhitney": float(u.pvalue)}
        row["effect"] = effect(row["a12"])
        if paired and len(x) == len(y):
            d = np.subtract(x, y)
            row["p_wilcoxon"] = float(wilcoxon(x, y).pvalue) if np.any(d != 0) else 1.0
        rows.append(row)
    for row, p in zip(rows, holm([r["p_mannwhitney"] for r in rows]), strict=True):
        row["p_holm"] = p
    return rows


def seeds_needed(effect_a12: float, most: int = 100, trials: int = 2000, seed: int = 0
                 ) -> int | None:
    """The fewest runs per arm with which a two-sided Mann-Whitney test at :data:`ALPHA`
    decides an effect of this A12 with probability :data:`POWER`, or None beyond
    ``most``. By simulation: two normal arms shifted by sqrt(2) * Phi^-1(A12) (the shift
    whose A12 this is), ``trials`` experiments per size, scipy's exact p where it has one;
    the smallest size with enough power, found by bisection over 2 to ``most``."""
    from scipy.stats import mannwhitneyu, norm

    if not 0.5 < effect_a12 <= 1.0:
        raise ValueError(f"an effect size A12 in (0.5, 1], not {effect_a12}")
    shift = math.sqrt(2) * norm.ppf(min(effect_a12, 1 - 1e-9))
    rng = np.random.default_rng(seed)

    def power(n: int) -> float:
        x = rng.standard_normal((trials, n)) + shift
        y = rng.standard_normal((trials, n))
        return float(np.mean(mannwhitneyu(x, y, axis=1).pvalue < ALPHA))

    if power(most) < POWER:
        return None
    low, high = 2, most
    while low < high:
        mid = (low + high) // 2
        low, high = (low, mid) if power(mid) >= POWER else (mid + 1, high)
    return low


def markdown(rows: list[dict[str, Any]], what: str) -> list[str]:
    """The pairwise table as Markdown lines, with the runs per arm (and a note of runs
    that coincide) and a sentence on what so few runs can decide."""
    paired = any("p_wilcoxon" in r for r in rows)
    head = ("| A | B | n A | n B | median A | median B | A12 (95 % interval) | effect | "
            "Mann-Whitney p | Holm p |" + (" Wilcoxon p |" if paired else ""))
    lines = [f"Pairwise tests of {what} (two-sided; A12: the chance that a run of A beats one "
             "of B, with a bootstrap interval; Holm: corrected over these pairs):", "", head,
             "|---" * (10 + paired) + "|"]
    for r in rows:
        lines.append(f"| {r['a']} | {r['b']} | {_n(r, 'a')} | {_n(r, 'b')} | "
                     f"{r['median_a']:.3f} | {r['median_b']:.3f} | {r['a12']:.2f} "
                     f"({r['a12_low']:.2f}-{r['a12_high']:.2f}) | {r['effect']} | "
                     f"{r['p_mannwhitney']:.3f} | {r['p_holm']:.3f} |"
                     + (f" {r['p_wilcoxon']:.3f} |" if paired else ""))
    if any(r.get("coinciding_a") or r.get("coinciding_b") for r in rows):
        lines += ["", "n marked *: that many of the arm's runs end on the same value as "
                  "another of its runs (they coincide, and count as fewer seeds)."]
    return lines


def _n(row: dict[str, Any], arm: str) -> str:
    same = row.get(f"coinciding_{arm}") or 0
    return f"{row[f'n_{arm}']}" + (f" ({same}*)" if same else "")
