"""A study's grid: cells from crossed and zipped axes, labelled by their values, and the tidy CSV of every run."""

import csv
import io
import json

import numpy as np
import pytest
import yaml
from toys import TOY

from mjx_space.config import ConfigError
from mjx_space.study import registration, spec
from mjx_space.study.analysis import analyse
from mjx_space.study.report import tidy_csv, tidy_rows

TINY = TOY


def study(tmp_path, grid, settings=None, claims=None):
    entry = {
        "baseline": "tiny",
        "runs": 2,
        "grid": grid,
        **({"settings": settings} if settings else {}),
        "claims": claims or [{"measure": "D0", "a": "nominal", "b": "static", "setting": "all", "direction": "less"}],
    }
    path = tmp_path / "g.yaml"
    path.write_text(yaml.safe_dump({"experiments": {"tiny": TINY}, "studies": {"g": entry}}, sort_keys=False))
    return spec.get_study("g", path)


def test_crossed_axes_give_every_combination_and_zipped_ones_change_together(tmp_path):
    s = study(tmp_path, {"cross": {"dim_h": [2, 3]}, "zip": {"n_transitions": [64, 128, 256], "n_epochs": [8, 4, 2]}})
    assert list(s.settings) == [
        f"dim_h={h},n_transitions={n},n_epochs={e}" for h in (2, 3) for n, e in ((64, 8), (128, 4), (256, 2))
    ]
    cfg = s.config("dim_h=3,n_transitions=256,n_epochs=2")
    assert (cfg.dim_h, cfg.n_transitions, cfg.n_epochs) == (3, 256, 2)
    assert len(s.claims) == 6  # setting: all names every cell


def test_a_list_valued_axis_labels_its_cells_by_items_and_a_trend_runs_along_another_axis(tmp_path):
    """Widths are lists: a cell's label joins their items with 'x', so that its commas still separate keys alone."""
    widths = {"encoder_hidden": [[8, 4], [16, 8]], "predictor_hidden": [[8], [16]]}
    trend = [{"measure": "D0", "trend": "dim_h", "a": "nominal", "direction": "increasing"}]
    s = study(tmp_path, {"cross": {"dim_h": [2, 3, 4]}, "zip": widths}, claims=trend)
    label = "dim_h=3,encoder_hidden=16x8,predictor_hidden=16"
    assert label in s.settings and len(s.settings) == 6
    cfg = s.config(label)
    assert (cfg.dim_h, cfg.encoder_hidden, cfg.predictor_hidden) == (3, (16, 8), (16,))
    assert sorted(c.label for c in s.claims) == [
        f"D0 nominal increasing along dim_h at encoder_hidden={e},predictor_hidden={p}"
        for e, p in (("16x8", 16), ("8x4", 8))
    ]


@pytest.mark.parametrize(
    "grid, needle",
    [
        ({"zip": {"n_transitions": [64, 128], "n_epochs": [8]}}, "as long as each other"),
        ({"cross": {"dim_h": []}}, "non-empty lists"),
        ({"cross": {"dim_h": [2]}, "zip": {"dim_h": [3]}}, "both crossed and zipped"),
        ({"cross": {"dim_h": [2, 2]}}, "appears twice"),
        ({"rows": {"dim_h": [2]}}, "cross: and/or zip:"),
        ({"cross": {"dim_hh": [2]}}, "unknown key 'dim_hh'"),
    ],
)
def test_a_bad_grid_is_one_line(tmp_path, grid, needle):
    with pytest.raises(ConfigError, match=needle):
        study(tmp_path, grid)


def test_the_tidy_csv_has_a_row_per_run_and_mode_with_the_cells_values(tmp_path):
    s = study(tmp_path, {"cross": {"dim_h": [2, 3]}})
    out = tmp_path / "out"
    for label, h in (("dim_h=2", 2), ("dim_h=3", 3)):
        recs = [
            {
                "run": r,
                "mode": m,
                "D0": 0.01 * h + 0.001 * r + (0.01 if m == "static" else 0),
                "D10": 0.001,
                "sv_h": [3.0, 2.0],
            }
            for r in range(2)
            for m in ("nominal", "static", "dynamic")
        ]
        (out / label).mkdir(parents=True)
        (out / label / "unfinished_runs.json").write_text(json.dumps(recs))
    registration.register(s, out, list(s.settings))
    rows = list(csv.DictReader(io.StringIO(tidy_csv(tidy_rows(s, analyse(s, out))))))
    assert len(rows) == 2 * 2 * 3
    assert list(rows[0])[:6] == ["setting", "experiment", "dim_h", "seed", "run", "mode"]
    one = next(r for r in rows if r["setting"] == "dim_h=3" and r["run"] == "1" and r["mode"] == "static")
    assert one["dim_h"] == "3" and one["seed"] == "0"
    assert float(one["D0"]) == pytest.approx(0.03 + 0.001 + 0.01)
    assert np.isclose(
        sum(float(r["D0"]) for r in rows), sum(0.01 * h + 0.001 * r for h in (2, 3) for r in range(2)) * 3 + 0.01 * 4
    )


def test_the_trend_test_is_pages_and_says_which_way():
    from scipy.stats import page_trend_test

    from mjx_space.inference import trend_test

    rng = np.random.default_rng(0)
    falling = np.array([3.0, 2.0, 1.5, 1.0]) * (1 + 0.1 * rng.random((10, 4)))
    down = trend_test(falling, "decreasing")
    assert down["p"] == pytest.approx(page_trend_test(falling, predicted_ranks=[4, 3, 2, 1]).pvalue)
    assert down["p"] < 1e-4 and down["testable"]
    assert trend_test(falling, "increasing")["p"] > 0.99
    assert down["median_a"] == pytest.approx(np.median(falling[:, -1]))  # the last cell against the first
    assert down["median_b"] == pytest.approx(np.median(falling[:, 0]))
    with pytest.raises(ValueError, match="increasing, decreasing"):
        trend_test(falling, "less")


def test_a_rate_has_wilsons_interval():
    from mjx_space.inference import rate

    hits, n, z = 7, 10, 1.959963984540054
    p = hits / n
    centre = (p + z**2 / (2 * n)) / (1 + z**2 / n)
    half = z * np.sqrt(p * (1 - p) / n + z**2 / (4 * n**2)) / (1 + z**2 / n)
    got = rate(hits, n)
    assert got["rate"] == 0.7
    assert (got["low"], got["high"]) == pytest.approx((centre - half, centre + half), abs=1e-9)


def test_a_trend_claim_runs_along_an_axis_at_each_value_of_the_others_and_is_tested(tmp_path):
    grid = {"cross": {"dim_h": [2, 3]}, "zip": {"n_transitions": [64, 128, 256], "n_epochs": [8, 4, 2]}}
    claim = {"measure": "D0", "trend": "n_transitions", "a": "nominal", "direction": "decreasing", "text": "falls"}
    s = study(tmp_path, grid, claims=[claim])
    assert [c.label for c in s.claims] == [
        "D0 nominal decreasing along n_transitions at dim_h=2",
        "D0 nominal decreasing along n_transitions at dim_h=3",
    ]
    assert [lb for lb, _ in s.claims[0].series] == [
        "dim_h=2,n_transitions=64,n_epochs=8",
        "dim_h=2,n_transitions=128,n_epochs=4",
        "dim_h=2,n_transitions=256,n_epochs=2",
    ]
    out = tmp_path / "out"
    rng = np.random.default_rng(1)
    for label, values in s.settings.items():
        d0 = {64: 0.03, 128: 0.02, 256: 0.01}[values.overrides["n_transitions"]]
        recs = [
            {"run": r, "mode": m, "D0": d0 * (1 + 0.2 * rng.random()), "D10": 0.001, "sv_h": [3.0, 2.0]}
            for r in range(2)
            for m in ("nominal", "static", "dynamic")
        ]
        (out / label).mkdir(parents=True)
        (out / label / "unfinished_runs.json").write_text(json.dumps(recs))
    registration.register(s, out, list(s.settings))
    tests = analyse(s, out).report["claims"]
    assert len(tests) == 2 and all(t["registration"].startswith("registered") for t in tests)  # read back as written
    assert all(t["runs"] == [0, 1] and t["p"] is None and not t["testable"] for t in tests)  # 2 runs cannot reach 0.01
    for bad, needle in (
        (claim | {"trend": "lr"}, "not an axis"),
        (claim | {"direction": "less"}, "increasing or decreasing|must be one of increasing"),
        (claim | {"b": "static"}, "neither b: nor setting:"),
    ):
        with pytest.raises(ConfigError, match=needle):
            study(tmp_path, grid, claims=[bad])
    with pytest.raises(ConfigError, match="a trend needs at least 3"):
        study(tmp_path, {"cross": {"n_transitions": [64, 128]}}, claims=[claim])


def test_a_reports_trend_claims_say_they_are_pages_test_and_reach_pages_smallest_p(tmp_path):
    """report.md of a grid with a testable trend claim names Page's test and gives the best adjusted p as the family
    size times Page's p with every run's cells in the axis's order (scipy), not 2^-N."""
    from scipy.stats import page_trend_test

    from mjx_space.study.report import TREND_NOTE, markdown

    grid = {"zip": {"n_transitions": [64, 128, 256], "n_epochs": [8, 4, 2]}}
    claim = {"measure": "D0", "trend": "n_transitions", "a": "nominal", "direction": "decreasing", "text": "falls"}
    s = study(tmp_path, grid, claims=[claim])
    out = tmp_path / "out"
    n_runs = 8
    for label, values in s.settings.items():
        d0 = {64: 0.03, 128: 0.02, 256: 0.01}[values.overrides["n_transitions"]]
        recs = [
            {"run": r, "mode": m, "D0": d0 * (1 + 0.01 * r), "D10": 0.001, "sv_h": [3.0, 2.0]}
            for r in range(n_runs)
            for m in ("nominal", "static", "dynamic")
        ]
        (out / label).mkdir(parents=True)
        (out / label / "unfinished_runs.json").write_text(json.dumps(recs))
    registration.register(s, out, list(s.settings))
    md = markdown(analyse(s, out))
    best = page_trend_test(np.tile([3.0, 2.0, 1.0], (n_runs, 1)), predicted_ranks=[3, 2, 1]).pvalue
    assert TREND_NOTE in md
    assert f"In a family of 1, a claim can reach an adjusted p of {best:.2g} at best (1 x {best:.2g}," in md
