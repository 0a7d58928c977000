"""A study's statistics: paired one-sided Wilcoxon tests, Holm's correction over a family, the smallest p a count of
pairs can reach, and the Hodges-Lehmann estimate of a paired log-ratio with its confidence interval from the signed-rank
distribution.

A claim compares one measure on two sides, run by run, in one of four directions: `less` (a < b, the test of
a - b < 0), `greater` (a > b, of b - a < 0), `at_most` with a margin (a <= margin x b, non-inferiority: the test of
log(a / b) - log(margin) < 0) or `equivalent` with bounds (low < a / b < high: two one-sided tests, `equivalence`); an
exploratory comparison may also be `differs` (the two-sided test of a - b). Pairs whose difference is zero are dropped
(Wilcoxon's own rule), so a claim's count is its non-tied pairs; one that cannot reach p < ALPHA at that count is
"cannot be shown at N pairs", not tested.
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
from scipy.stats import binomtest, norm, page_trend_test, wilcoxon

ALPHA = 0.01
LEVEL = 0.95  # the interval's confidence
DIRECTIONS = ("less", "greater", "at_most", "equivalent", "differs")
EXACT_MAX = 50  # pairs up to which the signed-rank distribution is counted exactly (scipy's own limit for "exact")


def differences(a: np.ndarray, b: np.ndarray, direction: str, margin: float | None = None) -> np.ndarray:
    """What the one-sided test of 'below zero' is run on: a - b (less), b - a (greater), log(a / b) - log(margin)
    (at_most)."""
    if direction in ("less", "differs"):
        return a - b
    if direction == "greater":
        return b - a
    if direction == "at_most":
        return np.log(a) - np.log(b) - math.log(margin)
    if direction == "equivalent":
        raise ValueError("direction equivalent is two tests: paired_test runs them (equivalence)")
    raise ValueError(f"direction: expected one of {', '.join(DIRECTIONS)}, got {direction!r}")


def smallest_p(n: int, two_sided: bool = False) -> float:
    """The smallest p the signed-rank test can give at n non-tied pairs: every pair one way, 2^-n (twice that
    two-sided)."""
    return min(1.0, (2.0 if two_sided else 1.0) * 0.5**n)


def holm(p: list[float]) -> list[float]:
    """Holm-Bonferroni adjusted p of one family, in the given order (NaN entries are left out of the family)."""
    idx = [i for i, v in enumerate(p) if np.isfinite(v)]
    order = sorted(idx, key=lambda i: p[i])
    m, out, running = len(order), [float("nan")] * len(p), 0.0
    for k, i in enumerate(order):
        running = max(running, min(1.0, (m - k) * p[i]))
        out[i] = running
    return out


@cache
def _signed_rank_counts(n: int) -> np.ndarray:
    """How many of the 2^n sign patterns give each value 0..n(n+1)/2 of the signed-rank statistic T+."""
    counts = np.zeros(n * (n + 1) // 2 + 1)
    counts[0] = 1.0
    for k in range(1, n + 1):
        counts[k:] = counts[k:] + counts[:-k].copy()
    return counts


def lower_rank(n: int, level: float = LEVEL) -> int:
    """The largest c with P(T+ < c) <= (1 - level) / 2 under the null: the interval runs from the c-th smallest Walsh
    average to the c-th largest (0: no interval at this level, too few pairs)."""
    tail = (1 - level) / 2
    if n <= EXACT_MAX:
        cdf = np.cumsum(_signed_rank_counts(n)) / 2.0**n
        return int(np.searchsorted(cdf, tail + 1e-12, side="right"))
    mean, sd = n * (n + 1) / 4, math.sqrt(n * (n + 1) * (2 * n + 1) / 24)
    return max(0, int(math.floor(mean - norm.ppf(1 - tail) * sd + 0.5)))


def hodges_lehmann(d: np.ndarray, level: float = LEVEL) -> tuple[float, float, float]:
    """The Hodges-Lehmann estimate of d's centre (the median of its Walsh averages) and its confidence interval from the
    signed-rank distribution (the shifts the two-sided signed-rank test at 1 - level does not reject); infinite ends
    where there are too few values for the level."""
    d = np.asarray(d, np.float64)
    if d.size == 0:
        return float("nan"), float("-inf"), float("inf")
    i, j = np.triu_indices(d.size)
    walsh = np.sort((d[i] + d[j]) / 2)
    c = lower_rank(d.size, level)
    if c < 1:
        return float(np.median(walsh)), float("-inf"), float("inf")
    return float(np.median(walsh)), float(walsh[c - 1]), float(walsh[walsh.size - c])


def one_sided_p(d: np.ndarray, alternative: str = "less") -> float:
    """The signed-rank p of d below zero (or, two-sided, of d's centre not zero), zeros dropped (NaN with none left)."""
    d = d[d != 0]
    if d.size == 0:
        return float("nan")
    return float(wilcoxon(d, alternative=alternative).pvalue)


def equivalence(a: np.ndarray, b: np.ndarray, bounds: tuple[float, float], alpha: float = ALPHA) -> dict:
    """Two one-sided signed-rank tests (TOST) that the paired ratio a / b lies inside bounds (low, high): of
    log(low) - log(a / b) < 0 and of log(a / b) - log(high) < 0, p the larger of the two; and the Hodges-Lehmann
    interval of log(a / b) at 1 - 2 alpha (98% at alpha 0.01), which lies inside the bounds where equivalence is shown
    by the intervals' reading. The count is the smaller of the two tests' non-tied pairs."""
    lr = np.log(np.asarray(a, np.float64) / np.asarray(b, np.float64))
    lo, hi = math.log(bounds[0]), math.log(bounds[1])
    d_low, d_high = lo - lr, lr - hi
    n = int(min(np.sum(d_low != 0), np.sum(d_high != 0)))
    _, low, high = hodges_lehmann(lr, 1 - 2 * alpha)
    return {
        "n": n,
        "n_way": int(np.sum((lr > lo) & (lr < hi))),
        "p_low": one_sided_p(d_low),
        "p_high": one_sided_p(d_high),
        "tost_low": low,
        "tost_high": high,
        "tost_level": 1 - 2 * alpha,
        "inside": bool(lo < low and high < hi),
    }


def paired_test(
    a: np.ndarray,
    b: np.ndarray,
    direction: str,
    margin: float | None = None,
    alpha: float = ALPHA,
    bounds: tuple[float, float] | None = None,
) -> dict:
    """One claim on paired values: medians, their ratio, the pairs the claim's way (for `differs`: a < b), the non-tied
    count, whether that count can reach alpha, the raw p (one-sided; two-sided for `differs`; None where the count
    cannot reach alpha), and the Hodges-Lehmann estimate of the paired log-ratio log(a / b) with its 95% interval (of a
    - b where a value is not positive)."""
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    tost = equivalence(a, b, bounds, alpha) if direction == "equivalent" else None
    d = np.log(a / b) if tost is not None else differences(a, b, direction, margin)
    n = tost["n"] if tost is not None else int(np.sum(d != 0))
    ratio_scale = bool(np.all(a > 0) and np.all(b > 0))
    centre, low, high = hodges_lehmann(np.log(a / b) if ratio_scale else a - b)
    med_a, med_b = float(np.median(a)), float(np.median(b))
    out = {
        "pairs": int(a.size),
        "n": n,
        "median_a": med_a,
        "median_b": med_b,
        "ratio": med_a / med_b if med_b else float("inf"),
        "n_way": tost["n_way"] if tost is not None else int(np.sum(d < 0)),
        "smallest_p": smallest_p(n, direction == "differs"),
        "testable": smallest_p(n, direction == "differs") < alpha,
        "estimate": "log_ratio" if ratio_scale else "difference",
        "hl": centre,
        "hl_low": low,
        "hl_high": high,
    }
    if tost is not None:
        out |= {k: v for k, v in tost.items() if k not in ("n", "n_way")}
        out["p"] = max(tost["p_low"], tost["p_high"]) if out["testable"] else None
        return out
    out["p"] = one_sided_p(d, "two-sided" if direction == "differs" else "less") if out["testable"] else None
    return out


def correct(tests: list[dict], alpha: float = ALPHA) -> list[dict]:
    """The family's tests with Holm-adjusted p (the testable ones form the family) and a verdict from the adjusted p:
    'shown', 'not shown' or 'cannot be shown at N pairs'."""
    adjusted = holm([t["p"] if t["p"] is not None else float("nan") for t in tests])
    out = []
    for t, adj in zip(tests, adjusted):
        t = dict(t, p_adjusted=None if not np.isfinite(adj) else adj, family=sum(np.isfinite(adjusted)))
        if not t["testable"]:
            t["verdict"] = f"cannot be shown at {t['n']} pairs"
        else:
            t["verdict"] = "shown" if adj < alpha else "not shown"
        out.append(t)
    return out


TRENDS = ("increasing", "decreasing")


def trend_test(values: np.ndarray, direction: str, alpha: float = ALPHA) -> dict:
    """A trend along an ordered axis, on paired runs: values (runs, cells) in the axis's order, Page's L test for
    ordered alternatives (`scipy.stats.page_trend_test`, one-sided: the cells' ranks within each run rise, or fall,
    along the axis). Beside it, as for a paired claim, the last cell against the first: medians, the runs whose last
    is beyond their first the claim's way, the Hodges-Lehmann ratio last / first with its 95% interval; the smallest p
    Page's test can give at these sizes (every run ranked in the order), and whether it reaches alpha."""
    if direction not in TRENDS:
        raise ValueError(f"direction: expected one of {', '.join(TRENDS)}, got {direction!r}")
    values = np.asarray(values, np.float64)
    runs, k = values.shape
    ranks = list(range(1, k + 1)) if direction == "increasing" else list(range(k, 0, -1))
    out = paired_test(values[:, -1], values[:, 0], "greater" if direction == "increasing" else "less", alpha=alpha)
    perfect = np.tile(np.array(ranks, np.float64), (runs, 1))
    best = float(page_trend_test(perfect, predicted_ranks=ranks).pvalue) if runs >= 2 and k >= 3 else 1.0
    out |= {"cells": k, "smallest_p": best, "testable": best < alpha}
    test = page_trend_test(values, predicted_ranks=ranks) if out["testable"] else None
    out["p"] = float(test.pvalue) if test is not None else None
    out["page_L"] = float(test.statistic) if test is not None else None
    return out


def rate(hits: int, n: int, level: float = 0.95) -> dict:
    """A share of runs with its Wilson interval (`scipy.stats.binomtest(...).proportion_ci`)."""
    ci = binomtest(hits, n).proportion_ci(confidence_level=level, method="wilson")
    return {"hits": hits, "n": n, "rate": hits / n if n else float("nan"), "low": float(ci.low), "high": float(ci.high)}
