"""The claims' tests against scipy on hand-made paired runs."""

import numpy as np
from scipy.stats import wilcoxon

from mjx_space.stats import CLAIMS, claim_tests, paired


def runs_from(values: dict[str, list[float]]) -> list[dict]:
    return [{"run": i, "mode": m, "D0": v, "D10": v / 10} for m, vs in values.items() for i, v in enumerate(vs)]


def test_pairs_by_run_and_tests_each_claim():
    rng = np.random.default_rng(0)
    base = rng.uniform(0.1, 0.2, 12)
    runs = runs_from({"nominal": list(base - 0.05), "static": list(base), "dynamic": list(base + 0.02 * rng.random(12))})
    rng.shuffle(runs)
    tests = claim_tests(runs)
    assert [(t["measure"], t["a"], t["b"], t["alternative"]) for t in tests] == list(CLAIMS)
    x, y = paired(runs, "D0", "nominal", "static")
    np.testing.assert_allclose(x, base - 0.05)
    first = tests[0]
    assert first["p"] == wilcoxon(base - 0.05, base, alternative="less").pvalue and first["p"] < 0.001
    assert first["median_diff"] == np.median(x - y)
    two_sided = tests[-1]
    assert two_sided["p"] == wilcoxon(x / 10, y / 10).pvalue


def test_missing_modes_are_skipped():
    runs = runs_from({"nominal": [0.1, 0.2, 0.3], "dynamic": [0.2, 0.3, 0.5]})
    assert [(t["a"], t["b"]) for t in claim_tests(runs)] == [("nominal", "dynamic")]
