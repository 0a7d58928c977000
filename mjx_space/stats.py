"""The sweep's built-in claims, the paper's five, run through the studies' statistics engine (`inference`).

Each claim is a paired one-sided Wilcoxon signed-rank test over the runs (a sweep's runs pair up), shown when p < ALPHA
(the same ALPHA). "a < b" is `inference`'s direction `less`; "a as low as b" (the paper's "D10 in the nominal mode is as
low as in the static mode") is its `at_most` with MARGIN, non-inferiority: the one-sided test of log(a / b) -
log(MARGIN) < 0 run by run. A sweep is not a study: its p are raw, in no Holm family, and its results.json keeps its
keys (`claim`: `less` or `as_low_as`). A claim that is not shown is reported as "not shown at N runs", never as holding
and never as equality."""

from __future__ import annotations

import numpy as np

from mjx_space.inference import ALPHA, differences, one_sided_p

MARGIN = 1.25  # "as low as": a's value at most this many times b's, run by run (the test's null: a / b >= MARGIN)

# (measure, mode a, mode b, claim): "less" claims a < b; "as_low_as" claims a < MARGIN x b (non-inferiority).
CLAIMS = (
    ("D0", "nominal", "static", "less"),
    ("D0", "static", "dynamic", "less"),
    ("D10", "nominal", "dynamic", "less"),
    ("D10", "static", "dynamic", "less"),
    ("D10", "nominal", "static", "as_low_as"),
)
RELATION = {"less": "<", "as_low_as": f"<= {MARGIN:g} x"}


def paired(runs: list[dict], measure: str, a: str, b: str) -> tuple[np.ndarray, np.ndarray]:
    """The measure of modes a and b over the runs that have both, in run order."""
    by = {(r["run"], r["mode"]): r[measure] for r in runs}
    ids = sorted({r["run"] for r in runs if (r["run"], a) in by and (r["run"], b) in by})
    return np.array([by[i, a] for i in ids]), np.array([by[i, b] for i in ids])


def holds(test: dict) -> bool:
    """Whether a tested claim is shown at ALPHA (for either kind, the one-sided p under ALPHA)."""
    return bool(test["p"] < ALPHA)


def claim_label(test: dict) -> str:
    """'D0 nominal < static', 'D10 nominal <= 1.25 x static'."""
    if test["claim"] == "as_low_as":
        return f"{test['measure']} {test['a']} <= {test.get('margin', MARGIN):g} x {test['b']}"
    if (
        test["claim"] not in RELATION
    ):  # a results.json of before 2026-12-17: recompute with claim_tests(results["runs"])
        return f"{test['measure']} {test['a']} {test['claim']} {test['b']} (an earlier version's test)"
    return f"{test['measure']} {test['a']} {RELATION[test['claim']]} {test['b']}"


DIRECTION = {"less": "less", "as_low_as": "at_most"}  # a sweep claim's kind -> inference's direction


def paired_claim(runs: list[dict], measure: str, a: str, b: str, claim: str = "less") -> dict | None:
    """One claim on any recorded measure (D0, a plugin measure's number...): medians, their ratio, the runs the claim's
    way, p.

    claim "less": the one-sided paired test of a < b; "as_low_as": of a <= MARGIN x b. None where no run has both modes.
    """
    if claim not in RELATION:
        raise ValueError(f"claim: expected one of {', '.join(RELATION)}, got {claim!r}")
    x, y = paired(runs, measure, a, b)
    if x.size == 0:
        return None
    d = differences(x, y, DIRECTION[claim], MARGIN if claim == "as_low_as" else None)
    p = one_sided_p(d) if x.size >= 2 else float("nan")
    test = {
        "measure": measure,
        "a": a,
        "b": b,
        "claim": claim,
        "alternative": "less",
        "n": int(x.size),
        "median_a": float(np.median(x)),
        "median_b": float(np.median(y)),
        "ratio": float(np.median(x) / np.median(y)),
        "median_diff": float(np.median(x - y)),
        "n_way": int(np.sum(d < 0)),
        "p": p,
    }
    if claim == "as_low_as":
        test["margin"] = MARGIN
        test["median_run_ratio"] = float(np.median(x / y))
    test["holds"] = holds(test) if np.isfinite(p) else None
    return test


def claim_tests(runs: list[dict]) -> list[dict]:
    """Every claim whose two modes are present: medians, their ratio, the count of runs that go the claim's way, p,
    whether it holds.

    Runs with a turning camera also have D0_pose and D10_pose: the claims are tested on them too.
    """
    pose = bool(runs) and "D0_pose" in runs[0]
    claims = CLAIMS + (tuple((f"{m}_pose", a, b, c) for m, a, b, c in CLAIMS) if pose else ())
    tests = (paired_claim(runs, measure, a, b, claim) for measure, a, b, claim in claims)
    return [t for t in tests if t is not None]


def verdict(test: dict) -> str:
    """'yes' where the claim is shown at ALPHA, else 'not shown at N runs' (never 'no' or 'equal')."""
    if test.get("holds") is None:
        return "-"
    return "yes" if test["holds"] else f"not shown at {test['n']} runs"


def way(test: dict) -> str:
    """How many runs go the claim's way, in words: 'a < b in 27 of 30 runs', 'a < 1.25 x b in 11 of 12 runs'."""
    rel = "<" if test["claim"] == "less" else f"< {test.get('margin', MARGIN):g} x"
    return f"{test['a']} {rel} {test['b']} in {test['n_way']} of {test['n']} runs"


def format_tests(tests: list[dict]) -> str:
    """The tests as a small table: medians, their ratio, the runs that go the claim's way, one-sided p, the verdict at
    ALPHA."""
    if not tests:
        return "(no claim of the paper compares these modes)"
    lines = [
        f"{'claim':34s} {'n':>3s} {'median a':>9s} {'median b':>9s} {'a / b':>6s} {'runs':>5s} {'p':>9s}  "
        f"verdict at p < {ALPHA}"
    ]
    for t in tests:
        lines.append(
            f"{claim_label(t):34s} {t['n']:3d} {t['median_a']:9.4f} {t['median_b']:9.4f} "
            f"{t['ratio']:6.2f} {t.get('n_way', ''):>5} {t['p']:9.2g}  {verdict(t)}"
        )
    if any(t["claim"] == "as_low_as" for t in tests):
        lines.append(
            f"('a <= {MARGIN:g} x b': non-inferiority, the one-sided test of log(a / b) < log({MARGIN:g}); "
            "'runs': how many go the claim's way)"
        )
    return "\n".join(lines)
