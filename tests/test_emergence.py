"""The emergence criterion: the chance level is the untrained control's D0 computed without its exploration, and a
run has emerged only below it and at p's dimension."""

import json
import shutil
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest
from scipy.stats import binomtest

from mjx_space.config import make_config, upgrade_recorded
from mjx_space.emergence import (
    CHANCE,
    FLAT_TOLERANCE,
    cells,
    chance_d0,
    curve_figure,
    emerged,
    least_exploration,
    main,
    map_figure,
    of_setting,
    threshold,
)

DOCS = Path(__file__).parent.parent / "docs"


@pytest.mark.slow
def test_the_chance_level_is_what_the_untrained_control_recorded():
    """D0 at the initial weights of the controls study's 20 runs, computed from their keys alone, is the D0 its
    `untrained` setting recorded after a whole sweep (exploration, epochs without updates, evaluation)."""
    results = json.loads((DOCS / "controls" / "untrained" / "results.json").read_text())
    cfg = make_config(upgrade_recorded(results["config"])).replace(objective="predict")
    got = chance_d0(cfg, results["seed"], cfg.n_runs)
    want = np.array([r["D0"] for r in sorted(results["runs"], key=lambda r: r["run"])])
    np.testing.assert_allclose(got, want, rtol=1e-5)


def test_the_threshold_is_numpys_5th_percentile():
    d0 = np.arange(1.0, 21.0)
    assert threshold(d0) == pytest.approx(1.95)  # 5% of the way from 1 to 20: 0.95 past the first order statistic


@pytest.mark.parametrize(
    "d0, twonn_h, twonn_p, want",
    [
        (0.007, 2.36, 2.07, True),  # the planar predictor's run 0
        (0.184, 2.36, 2.07, False),  # the chance level's D0: not below it
        (0.007, 2.5 + 1e-9, 2.07, False),  # just more than half a dimension away
        (0.007, 2.5 - 1e-9, 2.07, True),
        (0.007, 3.1, 2.9, True),  # a 3-D space
        (0.007, 2.2, 2.9, False),  # flat, but of a dimension below the space's
    ],
)
def test_a_run_has_emerged_below_the_chance_level_and_at_ps_dimension(d0, twonn_h, twonn_p, want):
    assert FLAT_TOLERANCE == 0.5
    assert emerged(d0, twonn_h, twonn_p, chance=0.15) is want


def test_a_settings_rate_counts_its_runs_by_the_criterion_with_wilsons_interval(tmp_path):
    """The committed predictor's and untrained control's settings against their own recorded D0 and TwoNN."""
    for label in ("predict", "untrained"):
        shutil.copytree(DOCS / "controls" / label, tmp_path / label)
    results = json.loads((tmp_path / "untrained" / "results.json").read_text())
    chance = threshold(np.array([r["D0"] for r in results["runs"]]))
    shape = json.loads((tmp_path / "predict" / "shape.json").read_text())
    runs = json.loads((tmp_path / "predict" / "results.json").read_text())["runs"]
    want = sum(
        r["D0"] < chance and abs(shape[str(r["run"])]["nominal"]["id_twonn_h"] - 2) < 0.5 for r in runs
    )  # every run of p's sample has TwoNN about 2.07
    got = of_setting(tmp_path / "predict", chance)["nominal"]
    assert got["hits"] == want and got["n"] == 20
    assert got["low"] <= got["rate"] <= got["high"]
    assert of_setting(tmp_path / "untrained", chance)["nominal"]["hits"] <= 1  # at most the runs under the 5th pct


def test_a_folder_without_runs_h_is_one_line_and_exit_2(tmp_path, capsys):
    (tmp_path / "x").mkdir()
    (tmp_path / "x" / "results.json").write_text(json.dumps({"runs": [{"run": 0, "mode": "nominal", "D0": 0.1}]}))
    assert main([str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "keeps no run's h" in err[0]
    assert not (tmp_path / "x" / CHANCE).exists()
    assert main([str(tmp_path / "x" / "results.json")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not a finished setting or study" in err[0]


def test_the_registered_curve_holds_the_papers_gradient_steps_in_every_cell():
    """emergence_curve changes the exploration alone: each setting's epochs x steps a epoch within 0.1% of the paper's
    781 x 50, its checkpoints about ten a run, 10,000 held-out transitions a run, the totals log-spaced."""
    from mjx_space.study import spec

    study = spec.get_study("emergence_curve")
    paper = (10 * 10_000 // 128) * 50
    totals = []
    for label in study.settings:
        cfg = study.config(label)
        steps = (cfg.n_rooms * cfg.n_transitions // cfg.batch_size) * cfg.n_epochs
        assert abs(cfg.n_rooms * cfg.n_heldout - 10_000) <= 1 and cfg.precision == "float32", label
        if cfg.n_epochs == 50 and cfg.n_rooms * cfg.n_transitions < 10_000:
            continue  # the two smallest amounts at the paper's 50 epochs
        assert abs(steps / paper - 1) < 1e-3, (label, steps)
        assert 9 <= cfg.n_epochs / cfg.chunk_epochs <= 11, label
        if cfg.n_rooms == 10:
            totals.append(cfg.n_rooms * cfg.n_transitions)
    ratios = np.diff(np.log10(sorted(totals)))
    assert len(totals) == 5 and sorted(totals)[0] == 1000 and sorted(totals)[-1] == 100_000
    np.testing.assert_allclose(ratios, 0.5, atol=0.001)


@pytest.mark.slow
def test_the_registered_map_crosses_dim_h_the_learning_rate_and_the_widths_at_quicks_size():
    from mjx_space.experiments import load_config
    from mjx_space.study import spec

    study = spec.get_study("emergence_map")
    quick = load_config("quick")
    cfgs = [study.config(label) for label in study.settings]
    assert len(cfgs) >= 12
    assert {c.dim_h for c in cfgs} == {2, 3, 8} and {c.lr for c in cfgs} == {3e-4, 3e-3, 3e-2}
    assert {c.encoder_hidden for c in cfgs} == {(15, 10, 5), (150, 100, 50)}
    for c in cfgs:
        assert (c.n_rooms, c.n_transitions, c.n_epochs, c.modes) == (
            quick.n_rooms,
            quick.n_transitions,
            quick.n_epochs,
            ("nominal",),
        )
    assert len(study.claims) == 6  # the trend along dim_h at each learning rate and width


def fake_setting(folder: Path, config: dict, d0: list[float], twonn_h: list[float], chance: float) -> None:
    """A finished setting as the figures read it: results (config, D0 per run), shape.json (TwoNN of h and p) and its
    chance level."""
    folder.mkdir(parents=True)
    runs = [{"run": i, "mode": "nominal", "D0": d} for i, d in enumerate(d0)]
    (folder / "results.json").write_text(json.dumps({"config": config, "runs": runs}))
    shape = {str(i): {"nominal": {"id_twonn_h": t, "id_twonn_p": 2.07}} for i, t in enumerate(twonn_h)}
    (folder / "shape.json").write_text(json.dumps(shape))
    (folder / CHANCE).write_text(json.dumps({"percentile": 5.0, "threshold": chance, "d0_untrained": []}))


def test_the_map_writes_each_cells_hits_and_wilson_interval_and_leaves_a_cell_not_run_grey(tmp_path):
    rng = np.random.default_rng(0)
    hits = {}
    for dim_h in (2, 3):
        for lr in (0.001, 0.01):
            if (dim_h, lr) == (3, 0.01):
                continue  # not run
            d0 = rng.uniform(0.005, 0.2, 10).tolist()
            twonn = rng.uniform(1.4, 2.6, 10).tolist()
            fake_setting(tmp_path / f"dim_h={dim_h},lr={lr}", {"dim_h": dim_h, "lr": lr}, d0, twonn, 0.15)
            hits[dim_h, lr] = sum(d < 0.15 and abs(t - 2) < 0.5 for d, t in zip(d0, twonn, strict=True))
    fig = map_figure(cells(tmp_path), "dim_h", "lr")
    rate_ax = fig.axes[0]
    texts = {(round(t.get_position()[1]), round(t.get_position()[0])): t.get_text() for t in rate_ax.texts}
    for (dim_h, lr), k in hits.items():
        ci = binomtest(k, 10).proportion_ci(method="wilson")
        assert texts[(2, 3).index(dim_h), (0.001, 0.01).index(lr)] == f"{k}/10\n[{ci.low:.2f}, {ci.high:.2f}]"
    assert texts[1, 1] == "not run"
    assert [t.get_text() for t in rate_ax.get_yticklabels()] == ["2", "3"]
    plt.close(fig)


def test_the_curve_draws_each_cells_median_d0_in_order_of_exploration_and_the_chance_level(tmp_path):
    rng = np.random.default_rng(1)
    want = {}
    for n_t in (1000, 100, 10000):
        d0 = rng.uniform(0.005, 0.05, 10).tolist()
        fake_setting(tmp_path / f"n_transitions={n_t}", {"n_rooms": 10, "n_transitions": n_t}, d0, [2.0] * 10, 0.16)
        want[10 * n_t] = np.median(d0)
    fake_setting(tmp_path / "rooms_1", {"n_rooms": 1, "n_transitions": 100000}, [0.01] * 10, [2.0] * 10, 0.16)
    fig = curve_figure(cells(tmp_path))
    ax = fig.axes[0]
    line = next(ln for ln in ax.get_lines() if ln.get_label() == "nominal")
    assert list(line.get_xdata()) == sorted(want)
    assert np.allclose(line.get_ydata(), [want[x] for x in sorted(want)])
    chance = next(ln for ln in ax.get_lines() if ln.get_label().startswith("chance"))
    assert np.allclose(chance.get_ydata(), 0.16)
    assert "rooms_1" in [t.get_text() for t in ax.get_legend().get_texts()]
    plt.close(fig)


def test_the_least_exploration_is_where_the_medians_stay_within_the_bound_from_there_on(tmp_path, capsys):
    """nominal's medians by hand: 0.030, 0.011 (inside 1.25 x 0.010), 0.0130 (outside), 0.0120, 0.0100 at the paper's
    100,000: the least from which every cell stays inside is 31,620, not the dip at 3,160; static never gets inside but
    at the paper's own cell."""
    totals = (1000, 3160, 10000, 31620, 100000)
    for total, nominal, static in zip(
        totals, (0.030, 0.011, 0.0130, 0.0120, 0.0100), (0.09, 0.08, 0.07, 0.06, 0.02), strict=True
    ):
        folder = tmp_path / f"n_transitions={total // 10}"
        fake_setting(
            folder, {"n_rooms": 10, "n_transitions": total // 10}, [nominal * f for f in (0.9, 1, 1.1)], [2.0] * 3, 0.16
        )
        results = json.loads((folder / "results.json").read_text())
        results["runs"] += [{"run": i, "mode": "static", "D0": static * f} for i, f in enumerate((0.8, 1, 1.3))]
        (folder / "results.json").write_text(json.dumps(results))
        shape = json.loads((folder / "shape.json").read_text())
        for i in shape:
            shape[i]["static"] = shape[i]["nominal"]
        (folder / "shape.json").write_text(json.dumps(shape))
    fake_setting(tmp_path / "rooms_1", {"n_rooms": 1, "n_transitions": 100000}, [0.001] * 3, [2.0] * 3, 0.16)
    least = least_exploration(cells(tmp_path))
    assert least["nominal"]["least_transitions"] == 31620
    assert least["nominal"]["bound"] == pytest.approx(1.25 * 0.0100)
    assert least["static"]["least_transitions"] == 100000
    assert least_exploration(cells(tmp_path), within=4.0)["static"]["least_transitions"] == 3160
    assert main([str(tmp_path), "--curve"]) == 0
    assert "nominal: the least exploration whose median D0 stays within 1.25 x" in capsys.readouterr().out
    assert json.loads((tmp_path / "least_exploration.json").read_text())["nominal"]["least_transitions"] == 31620
    shutil.rmtree(tmp_path / "n_transitions=10000")
    with pytest.raises(ValueError, match="0 cells at 100,000 transitions"):
        least_exploration(cells(tmp_path))


def test_the_map_refuses_keys_no_setting_has_in_one_line(tmp_path, capsys):
    fake_setting(tmp_path / "a", {"dim_h": 2, "lr": 0.01}, [0.01], [2.0], 0.15)
    assert main([str(tmp_path), "--map", "dim_h", "width"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no finished setting has the keys 'dim_h' and 'width'" in err[0]


def test_the_maps_criterion_table_is_the_committed_runs():
    """docs/emergence.md's table of the map's runs by dim_h: how many emerged by the committed criterion, and the
    medians of D0, the probe's R^2 and TwoNN of h among them and among the rest, from each cell's files."""
    from mjx_space.emergence import settings

    docs = DOCS
    page = (docs / "emergence.md").read_text()
    rows: dict[int, list[tuple]] = {}
    for cell in settings(docs / "emergence_map"):
        results = json.loads((cell / "results.json").read_text())
        shape = json.loads((cell / "shape.json").read_text())
        verdicts = of_setting(cell)["nominal"]["runs"]
        for r in results["runs"]:
            s = shape[str(r["run"])]["nominal"]
            rows.setdefault(results["config"]["dim_h"], []).append(
                (verdicts[r["run"]], r["D0"], s["probe_r2"], s["id_twonn_h"])
            )
    for dim_h, runs in rows.items():
        med = [np.median([x[1:] for x in runs if x[0] is e], axis=0) for e in (True, False)]
        cells = [f"{sum(x[0] for x in runs)} of {len(runs)}"] + [f"{m[0]:.3f}, {m[1]:.3f}, {m[2]:.2f}" for m in med]
        assert f"| {dim_h} | " + " | ".join(cells) + " |" in page, (dim_h, cells)


def test_the_maps_claims_table_is_its_report():
    """docs/emergence.md's table of the map's registered claims: each one's interval, Page's p, Holm's p and verdict,
    as the committed report.json gives them."""
    page = (DOCS / "emergence.md").read_text()
    report = json.loads((DOCS / "emergence_map" / "report.json").read_text())
    assert len(report["claims"]) == 6
    for c in report["claims"]:
        hl = f"{np.exp(c['hl']):.3g}" + f" [{np.exp(c['hl_low']):.3g}, {np.exp(c['hl_high']):.3g}]"
        assert f"| {c['n_way']} of 10 | {hl} | {c['p']:.2g} | {c['p_adjusted']:.2f} | {c['verdict']} |" in page, c[
            "label"
        ]
