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

from itertools import combinations
from typing import Any

import numpy as np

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


def pairwise(samples: dict[str, list[float]], paired: bool = False) -> list[dict[str, Any]]:
    """For each pair of arms (in order): medians, A12 and its word, the Mann-Whitney U
    test's U and p, and with ``paired`` (runs in the same order, by seed) the Wilcoxon
    signed-rank test's p."""
    from scipy.stats import mannwhitneyu, wilcoxon  # here: scipy.stats is slow to import

    rows = []
    for a, b in combinations(samples, 2):
        x, y = samples[a], samples[b]
        if not x or not y:
            continue
        u = mannwhitneyu(x, y, alternative="two-sided")
        row = {"a": a, "b": b, "n_a": len(x), "n_b": len(y), "median_a": float(np.median(x)),
               "median_b": float(np.median(y)), "a12": a12(x, y), "u": float(u.statistic),
               "p_mannwhitney": float(u.pvalue)}
        row["effect"] = effect(row["a12"])
        if paired and len(x) == len(y):
            d = np.subtract(x, y)
            row["p_wilcoxon"] = float(wilcoxon(x, y).pvalue) if np.any(d != 0) else 1.0
        rows.append(row)
    return rows


def markdown(rows: list[dict[str, Any]], what: str) -> list[str]:
    """The pairwise table as Markdown lines."""
    paired = any("p_wilcoxon" in r for r in rows)
    head = "| A | B | median A | median B | A12 | effect | Mann-Whitney p |" + \
        (" Wilcoxon p |" if paired else "")
    lines = [f"Pairwise tests of {what} (two-sided; A12: the chance that a run of A beats one "
             "of B):", "", head, "|---" * (7 + paired) + "|"]
    for r in rows:
        lines.append(f"| {r['a']} | {r['b']} | {r['median_a']:.3f} | {r['median_b']:.3f} | "
                     f"{r['a12']:.2f} | {r['effect']} | {r['p_mannwhitney']:.3f} |"
                     + (f" {r['p_wilcoxon']:.3f} |" if paired else ""))
    return lines
