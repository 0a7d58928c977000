"""The claims' tests against scipy on hand-made paired runs."""

import numpy as np
import pytest
from scipy.stats import wilcoxon

from mjx_space.stats import CLAIMS, MARGIN, claim_tests, format_tests, paired, verdict


def runs_from(values: dict[str, list[float]]) -> list[dict]:
    return [{"run": i, "mode": m, "D0": v, "D10": v / 10} for m, vs in values.items() for i, v in enumerate(vs)]


def test_pairs_by_run_and_tests_each_claim():
    rng = np.random.default_rng(0)
    base = rng.uniform(0.1, 0.2, 12)
    runs = runs_from(
        {"nominal": list(base - 0.05), "static": list(base), "dynamic": list(base + 0.02 * rng.random(12))}
    )
    rng.shuffle(runs)
    tests = claim_tests(runs)
    assert [(t["measure"], t["a"], t["b"], t["claim"]) for t in tests] == list(CLAIMS)
    x, y = paired(runs, "D0", "nominal", "static")
    np.testing.assert_allclose(x, base - 0.05)
    first = tests[0]
    assert first["p"] == wilcoxon(base - 0.05, base, alternative="less").pvalue and first["p"] < 0.001
    assert first["median_diff"] == np.median(x - y)
    assert first["holds"] is True
    as_low = tests[
        -1
    ]  # D10 nominal <= 1.25 x static: every run's nominal / static is 0.5-0.75, so 12 of 12 go the claim's way
    assert as_low["claim"] == "as_low_as" and as_low["margin"] == MARGIN == 1.25
    assert as_low["n_way"] == 12 and as_low["p"] == pytest.approx(0.5**12) and as_low["holds"] is True
    assert as_low["ratio"] == pytest.approx(np.median(x) / np.median(y))


def test_as_low_as_is_a_non_inferiority_test_with_its_margin():
    """A ratio under the margin in each run is shown; a ratio of 1.2 in half the runs and 1.3 in the rest is not."""
    rng = np.random.default_rng(1)
    base = rng.uniform(0.1, 0.2, 10)
    under = claim_tests(runs_from({"nominal": list(base * 1.2), "static": list(base)}))[-1]
    assert under["p"] == pytest.approx(0.5**10) and under["holds"] is True and verdict(under) == "yes"
    ratio = np.where(np.arange(10) % 2 == 0, 1.2, 1.3) * np.exp(rng.normal(0, 0.001, 10))
    mixed = claim_tests(runs_from({"nominal": list(base * ratio), "static": list(base)}))[-1]
    assert mixed["p"] == pytest.approx(wilcoxon(np.log(ratio) - np.log(1.25), alternative="less").pvalue)
    assert mixed["holds"] is False and verdict(mixed) == "not shown at 10 runs"
    above = claim_tests(runs_from({"nominal": list(base * 1.5), "static": list(base)}))[-1]
    assert above["p"] > 0.99 and above["n_way"] == 0
    table = format_tests([under, mixed])
    assert "D10 nominal <= 1.25 x static" in table and "not shown at 10 runs" in table and "equal" not in table


def test_a_claim_not_shown_is_never_no_or_equal():
    """A "<" claim with p above ALPHA is "not shown at N runs": too few runs is not evidence of the opposite."""
    x, y = np.array([0.10, 0.22, 0.30, 0.37]), np.array([0.11, 0.2, 0.33, 0.41])
    test = claim_tests(runs_from({"nominal": list(x), "static": list(y)}))[0]
    assert test["p"] == pytest.approx(wilcoxon(x - y, alternative="less").pvalue) and test["p"] == pytest.approx(3 / 16)
    assert test["holds"] is False and verdict(test) == "not shown at 4 runs"


def test_missing_modes_are_skipped():
    runs = runs_from({"nominal": [0.1, 0.2, 0.3], "dynamic": [0.2, 0.3, 0.5]})
    assert [(t["a"], t["b"]) for t in claim_tests(runs)] == [("nominal", "dynamic")]


def test_report_only_rederives_a_sweeps_tests_keeps_what_they_replace_and_is_idempotent(tmp_path, capsys):
    """An old results.json (a retired 'not greater' test) gets today's claims, scipy's p, the date and the replaced
    tests; its sweep.log a dated section; a second pass writes nothing."""
    import json

    from mjx_space.sweep import main

    rng = np.random.default_rng(2)
    base = rng.uniform(0.1, 0.2, 10)
    runs = runs_from(
        {"nominal": list(base * 0.5), "static": list(base), "dynamic": list(base * 1.5 + 0.01 * rng.random(10))}
    )
    old = [
        {
            "measure": "D10",
            "a": "nominal",
            "b": "static",
            "claim": "not_greater",
            "alternative": "greater",
            "n": 10,
            "p": 0.99,
        }
    ]
    (tmp_path / "results.json").write_text(json.dumps({"runs": runs, "tests": old}))
    (tmp_path / "sweep.log").write_text("D10 nominal not > static ... no excess\n")
    assert main(["--out", str(tmp_path), "--report-only"]) == 0
    res = json.loads((tmp_path / "results.json").read_text())
    assert [(t["measure"], t["a"], t["b"], t["claim"]) for t in res["tests"]] == list(CLAIMS)
    fifth = res["tests"][4]
    x, y = base / 20, base / 10
    assert fifth["p"] == pytest.approx(wilcoxon(np.log(x / y) - np.log(MARGIN), alternative="less").pvalue)
    (entry,) = res["tests_rederived"]
    assert entry["replaced"] == old and len(entry["date"]) == 10
    log = (tmp_path / "sweep.log").read_text()
    assert log.startswith("D10 nominal not > static ... no excess\n") and f"# re-derived on {entry['date']}" in log
    assert "D10 nominal <= 1.25 x static" in log.split("# re-derived")[1]
    capsys.readouterr()
    assert main(["--out", str(tmp_path), "--report-only"]) == 0
    assert "its tests are today's already: nothing written" in capsys.readouterr().out
    assert json.loads((tmp_path / "results.json").read_text()) == res
    assert main(["--out", str(tmp_path / "none"), "--report-only"]) == 2


def test_every_committed_sweeps_tests_are_todays():
    """No committed results.json holds a test that today's stats would not give (`--report-only` re-derives them)."""
    import json
    from pathlib import Path

    from mjx_space.results import strict

    root = Path(__file__).parents[1]
    stale = []
    for path in sorted([*root.glob("docs/**/results.json"), *root.glob("results/**/results.json")]):
        res = json.loads(path.read_text())
        if "runs" in res and "tests" in res and strict(claim_tests(res["runs"])) != res["tests"]:
            stale.append(str(path.relative_to(root)))
    assert not stale, f"run python -m mjx_space.sweep --out DIR --report-only for: {stale[:5]}"
