"""The paper's claims as paired Wilcoxon signed-rank tests over runs (the runs of a sweep pair up)."""

from __future__ import annotations

import numpy as np
from scipy.stats import wilcoxon

# (measure, mode a, mode b, alternative): "less" tests the claim a < b; "two-sided" that a and b differ.
CLAIMS = (
    ("D0", "nominal", "static", "less"),
    ("D0", "static", "dynamic", "less"),
    ("D10", "nominal", "dynamic", "less"),
    ("D10", "static", "dynamic", "less"),
    ("D10", "nominal", "static", "two-sided"),
)


def paired(runs: list[dict], measure: str, a: str, b: str) -> tuple[np.ndarray, np.ndarray]:
    """The measure of modes a and b over the runs that have both, in run order."""
    by = {(r["run"], r["mode"]): r[measure] for r in runs}
    ids = sorted({r["run"] for r in runs if (r["run"], a) in by and (r["run"], b) in by})
    return np.array([by[(i, a)] for i in ids]), np.array([by[(i, b)] for i in ids])


def claim_tests(runs: list[dict]) -> list[dict]:
    """Every claim whose two modes are present: medians, the median paired difference, the p-value.

    Runs with a turning camera also have D0_pose and D10_pose: the claims are tested on them too.
    """
    out = []
    pose = bool(runs) and "D0_pose" in runs[0]
    claims = CLAIMS + (tuple((f"{m}_pose", a, b, alt) for m, a, b, alt in CLAIMS) if pose else ())
    for measure, a, b, alternative in claims:
        x, y = paired(runs, measure, a, b)
        if x.size == 0:
            continue
        p = float(wilcoxon(x, y, alternative=alternative).pvalue) if x.size >= 2 and np.any(x != y) else float("nan")
        out.append({"measure": measure, "a": a, "b": b, "alternative": alternative, "n": int(x.size),
                    "median_a": float(np.median(x)), "median_b": float(np.median(y)),
                    "median_diff": float(np.median(x - y)), "p": p})
    return out


def format_tests(tests: list[dict]) -> str:
    """The tests as a small table (one-sided tests read 'a < b')."""
    lines = [f"{'claim':34s} {'n':>3s} {'median a':>9s} {'median b':>9s} {'p':>9s}"]
    for t in tests:
        rel = "<" if t["alternative"] == "less" else "~"
        lines.append(f"{t['measure'] + ' ' + t['a'] + ' ' + rel + ' ' + t['b']:34s} {t['n']:3d} "
                     f"{t['median_a']:9.4f} {t['median_b']:9.4f} {t['p']:9.2g}")
    return "\n".join(lines)
