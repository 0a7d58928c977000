"""A study's statistics against closed forms and scipy: Holm's adjustment, the smallest reachable p, the signed-rank
distribution, and the Hodges-Lehmann interval as the inversion of scipy's exact two-sided test."""

import math

import numpy as np
import pytest
from scipy.stats import wilcoxon

from mjx_space import inference


def test_holm_against_the_hand_computed_adjustment():
    # sorted 0.005, 0.01, 0.03, 0.04 times 4, 3, 2, 1 = 0.02, 0.03, 0.06, 0.04 -> running max 0.02, 0.03, 0.06, 0.06
    assert inference.holm([0.01, 0.04, 0.03, 0.005]) == pytest.approx([0.03, 0.06, 0.06, 0.02])
    assert inference.holm([0.5, 0.9]) == pytest.approx([1.0, 1.0])
    adj = inference.holm([0.001, float("nan"), 0.02])  # NaN is not in the family: m = 2
    assert adj[0] == pytest.approx(0.002) and math.isnan(adj[1]) and adj[2] == pytest.approx(0.02)


def test_holm_is_bonferroni_for_the_smallest_and_never_below_the_raw_p():
    p = np.random.default_rng(0).uniform(0, 0.2, 17).tolist()
    adj = inference.holm(p)
    assert min(adj) == pytest.approx(min(1, 17 * min(p)))
    assert all(a >= r for a, r in zip(adj, p))


@pytest.mark.parametrize("n", [1, 5, 6, 7, 10, 20])
def test_the_smallest_p_is_scipys_exact_p_with_every_pair_the_claims_way(n):
    d = -np.arange(1, n + 1, dtype=float)
    assert inference.smallest_p(n) == pytest.approx(wilcoxon(d, alternative="less", method="exact").pvalue)


def test_six_pairs_cannot_reach_the_threshold_and_seven_can():
    assert inference.smallest_p(6) == pytest.approx(0.015625) and not inference.smallest_p(6) < inference.ALPHA
    assert inference.smallest_p(7) == pytest.approx(0.0078125)
    t = inference.paired_test(np.array([1, 2, 3, 4, 5, 6, 7, 7.0]), np.array([2, 3, 4, 5, 6, 7, 8, 7.0]), "less")
    assert t["n"] == 7 and t["testable"] and t["p"] == pytest.approx(0.0078125)  # the tie is dropped
    t = inference.paired_test(np.arange(1, 7.0), np.arange(2, 8.0), "less")
    assert not t["testable"] and t["p"] is None
    assert inference.correct([t])[0]["verdict"] == "cannot be shown at 6 pairs"


@pytest.mark.parametrize("n", [3, 8, 12])
def test_the_signed_rank_counts_are_the_enumerated_distribution(n):
    from itertools import product

    ranks = np.arange(1, n + 1)
    enumerated = np.bincount([int(ranks[np.array(s, bool)].sum()) for s in product([0, 1], repeat=n)])
    np.testing.assert_array_equal(inference._signed_rank_counts(n), enumerated)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("n", [6, 10, 20])
def test_the_interval_is_the_shifts_scipys_two_sided_exact_test_keeps(seed, n):
    """Each end of the interval is a Walsh average; just inside it the two-sided exact test at 5% keeps the shift, just
    outside it rejects: the interval is the test inverted (Hollander and Wolfe)."""
    d = np.random.default_rng(seed).normal(0.3, 1.0, n)
    centre, low, high = inference.hodges_lehmann(d)
    i, j = np.triu_indices(n)
    walsh = np.sort((d[i] + d[j]) / 2)
    assert centre == pytest.approx(np.median(walsh)) and low in walsh and high in walsh
    gap = np.min(np.diff(walsh)) / 4
    p = lambda shift: wilcoxon(d - shift, method="exact").pvalue  # noqa: E731
    assert p(low + gap) > 0.05 and p(high - gap) > 0.05
    assert p(low - gap) <= 0.05 and p(high + gap) <= 0.05


def test_too_few_pairs_have_no_interval():
    assert inference.lower_rank(5) == 0  # P(T+ = 0) = 1/32 > 0.025
    assert inference.lower_rank(6) == 1  # P(T+ = 0) = 1/64 <= 0.025 < P(T+ <= 1) = 2/64
    assert np.isinf(inference.hodges_lehmann(np.arange(5.0))[1])


def test_the_normal_approximation_continues_the_exact_ranks():
    exact = inference.lower_rank(inference.EXACT_MAX)
    mean, sd = 50 * 51 / 4, math.sqrt(50 * 51 * 101 / 24)
    assert abs(exact - (mean - 1.959964 * sd)) < 1.5
    assert inference.lower_rank(51) >= exact


def test_directions_test_the_claims_side():
    a, b = np.array([1.0, 2, 3, 4, 5, 6, 7, 8, 9, 10]), np.array([2.0, 3, 4, 5, 6, 7, 8, 9, 10, 11])
    less = inference.paired_test(a, b, "less")
    greater = inference.paired_test(b, a, "greater")
    assert less["p"] == pytest.approx(greater["p"]) == pytest.approx(2.0**-10)
    assert inference.paired_test(a, b, "greater")["p"] == pytest.approx(1.0)
    # a <= 1.25 x b: log(a / b) - log(1.25) < 0 in every run
    t = inference.paired_test(1.2 * b, b, "at_most", 1.25)
    assert t["p"] == pytest.approx(
        wilcoxon(np.log(1.2 / 1.25) + np.zeros(10) + np.linspace(0, 1e-9, 10), alternative="less").pvalue
    )
    assert t["hl"] == pytest.approx(math.log(1.2)) and t["ratio"] == pytest.approx(1.2)
    with pytest.raises(ValueError, match="direction"):
        inference.differences(a, b, "equal")


def test_a_measure_not_positive_is_estimated_as_a_difference():
    t = inference.paired_test(np.array([0.0, 1, 2, 3, 4, 5, 6]), np.array([1.0, 2, 3, 4, 5, 6, 7]), "less")
    assert t["estimate"] == "difference" and t["hl"] == pytest.approx(-1.0)


def test_the_verdict_comes_from_the_adjusted_p():
    tests = [
        {"p": 0.004, "testable": True, "n": 10},
        {"p": 0.006, "testable": True, "n": 10},
        {"p": None, "testable": False, "n": 5},
    ]
    out = inference.correct(tests)
    assert [t["p_adjusted"] for t in out[:2]] == pytest.approx([0.008, 0.008]) and out[2]["p_adjusted"] is None
    assert [t["verdict"] for t in out] == ["shown", "shown", "cannot be shown at 5 pairs"]
    out = inference.correct([{"p": 0.004, "testable": True, "n": 10}] * 3)
    assert {t["verdict"] for t in out} == {"not shown"}  # 0.012 each: under 0.01 raw, not after Holm


def test_equivalence_is_two_one_sided_tests_and_the_98_interval_inside_the_bounds():
    """TOST against scipy: p is the larger of the two one-sided signed-rank p (log(0.8) - log r < 0, log r - log(1.25) <
    0); paired ratios near 1 are shown equivalent, ratios near 0.75 (the ether's 25% lower D0) are not, whichever way
    the one-sided non-inferiority test would read them."""
    rng = np.random.default_rng(3)
    b = rng.uniform(0.005, 0.01, 20)
    for ratio, shown in ((1.0, True), (0.75, False), (1.3, False)):
        a = b * ratio * np.exp(rng.normal(0, 0.03, 20))
        t = inference.paired_test(a, b, "equivalent", bounds=(0.8, 1.25))
        lr = np.log(a / b)
        p_low = wilcoxon(math.log(0.8) - lr, alternative="less").pvalue
        p_high = wilcoxon(lr - math.log(1.25), alternative="less").pvalue
        assert t["p"] == pytest.approx(max(p_low, p_high)) and t["n"] == 20
        assert (t["p"] < inference.ALPHA) is shown and t["inside"] is shown
        assert t["tost_level"] == pytest.approx(0.98) and t["tost_low"] < t["hl"] < t["tost_high"]
        assert t["n_way"] == int(np.sum((a / b > 0.8) & (a / b < 1.25)))
    low = inference.paired_test(b * 0.75, b, "at_most", margin=1.25)  # non-inferiority passes the same data
    assert low["p"] < inference.ALPHA


def test_an_equivalence_claim_needs_bounds_and_a_why(tmp_path):
    import yaml

    from mjx_space.config import ConfigError
    from mjx_space.study import spec

    tiny = {"n_runs": 2, "n_rooms": 2, "n_transitions": 128, "n_epochs": 1, "batch_size": 64, "grid_n": 3}
    claim = {"measure": "D0", "a": "h4/nominal", "b": "default/nominal", "direction": "equivalent"}
    for extra, needle in (
        ({}, "needs bounds"),
        ({"bounds": [1.2, 0.8], "why": "x"}, "needs bounds"),
        ({"bounds": [0.8, 1.25]}, "need why"),
        ({"margin": 1.25, "bounds": [0.8, 1.25], "why": "x"}, "margin is for direction at_most only"),
    ):
        entry = {
            "baseline": "tiny",
            "runs": 2,
            "settings": {"default": {}, "h4": {"dim_h": 4}},
            "claims": [claim | extra],
        }
        path = tmp_path / "e.yaml"
        path.write_text(yaml.safe_dump({"experiments": {"tiny": tiny}, "studies": {"s": entry}}))
        with pytest.raises(ConfigError, match=needle):
            spec.get_study("s", path)
    entry["claims"] = [claim | {"bounds": [0.8, 1.25], "why": "the unrelated runs' spread"}]
    path.write_text(yaml.safe_dump({"experiments": {"tiny": tiny}, "studies": {"s": entry}}))
    (c,) = spec.get_study("s", path).claims
    assert c.label == "D0 h4/nominal within [0.8, 1.25] x default/nominal" and c.why == "the unrelated runs' spread"
    assert "why" not in c.as_dict() and c.as_dict()["bounds"] == [0.8, 1.25]
    assert c.sha256 == spec.Claim(c.measure, c.a, c.b, c.direction, None, "", (0.8, 1.25), "another why").sha256
