"""The report's tables beyond the claims (mjx_space.study.tables), on synthetic runs against numpy and scipy, and the
committed studies' entries: the ablation's settings change one part each, the robustness variants run at the paper's
size."""

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from toys import TOY

from mjx_space.config import MODES
from mjx_space.experiments import load_config
from mjx_space.study import registration, spec
from mjx_space.study import tables as study_tables
from mjx_space.study.analysis import analyse

TINY = TOY | {"n_runs": 8}


def synthetic(shift: float, flat: bool, seed: int) -> list[dict]:
    """Eight runs per mode: D0 rising by shift x (run + 1), h flat (third singular value 8 of 400) or not (200)."""
    rng = np.random.default_rng(seed)
    return [
        {
            "run": run,
            "mode": mode,
            "D0": d0 + shift * (run + 1) + 1e-4 * rng.random(),
            "D10": d0 / 5 + 1e-5 * rng.random(),
            "sv_h": [500.0, 400.0, 8.0 if flat else 200.0],
            "sv_p": [1.0, 0.9],
        }
        for run in range(8)
        for mode, d0 in zip(MODES, (0.007, 0.02, 0.04))
    ]


def study_folder(
    tmp_path: Path,
    runs: dict[str, list[dict]],
    claims: list[dict],
    explore: list[dict] | None = None,
    tables: list[str] | None = None,
):
    """A study of tiny settings whose folders hold only the given runs (as an unfinished sweep's published runs), its
    claims registered as its settings start."""
    entry = {
        "baseline": "tiny",
        "runs": 8,
        "settings": {label: {} for label in runs},
        "claims": claims,
        **({"explore": explore} if explore else {}),
        **({"tables": tables} if tables else {}),
    }
    path = tmp_path / "my.yaml"
    path.write_text(yaml.safe_dump({"experiments": {"tiny": TINY}, "studies": {"demo": entry}}, sort_keys=False))
    for label, recs in runs.items():
        (tmp_path / "out" / label).mkdir(parents=True)
        (tmp_path / "out" / label / "unfinished_runs.json").write_text(json.dumps(recs))
    study = spec.get_study("demo", path)
    registration.register(study, tmp_path / "out", list(runs))
    return analyse(study, tmp_path / "out")


def test_medians_and_changes_are_numpys_and_flat_sheets_are_counted(tmp_path):
    runs = {"defaults": synthetic(0.0, True, 0), "no_look": synthetic(0.001, False, 1)}
    res = study_folder(
        tmp_path,
        runs,
        [{"measure": "D0", "setting": "all", "a": "nominal", "b": "static", "direction": "less"}],
        tables=["changes"],
    )
    a = np.array([r["D0"] for r in runs["no_look"] if r["mode"] == "static"])
    b = np.array([r["D0"] for r in runs["defaults"] if r["mode"] == "static"])
    med = res.report["tables"]["medians"]["no_look"]["static"]
    assert med["D0"] == {"median": np.median(a), "q25": np.quantile(a, 0.25), "q75": np.quantile(a, 0.75)}
    assert med["flat"] == 0 and res.report["tables"]["medians"]["defaults"]["static"]["flat"] == 8
    assert med["sv3_sv2"] == pytest.approx(0.5) and med["dim_h_count"] == 3 and med["dim_p_count"] == 2
    assert res.report["tables"]["changes"]["no_look"]["static D0"]["median_change"] == pytest.approx(np.median(a - b))
    assert f"{np.median(a - b):+.4f}" in "\n".join(res.lines["changes"])


def test_a_setting_that_does_not_touch_a_mode_says_same_runs(tmp_path):
    base = synthetic(0.0, True, 0)
    moved = [{**r, "D0": r["D0"] * 2} if r["mode"] == "static" else r for r in base]
    res = study_folder(
        tmp_path,
        {"defaults": base, "static_only": moved},
        [{"measure": "D0", "setting": "all", "a": "nominal", "b": "static", "direction": "less"}],
        tables=["changes"],
    )
    row = res.report["tables"]["changes"]["static_only"]
    assert row["nominal D0"]["same_runs"] and row["dynamic D10"]["same_runs"] and not row["static D0"]["same_runs"]
    assert "| static_only | same runs | same runs |" in "\n".join(res.lines["changes"])


def test_the_grid_of_claims_within_a_setting_gives_holms_verdicts_and_bolds_what_is_not_shown(tmp_path):
    """Two settings of 8 runs, each ordering every run its way (p = 2^-8 raw): at 2 claims Holm gives 2 x 2^-8 = 0.0078,
    shown; the setting whose nominal is worse than static in every run is not shown (adjusted p 1)."""
    good = synthetic(0.0, True, 0)
    bad = [{**r, "D0": 0.05 + 0.001 * r["run"]} if r["mode"] == "nominal" else r for r in good]
    claims = [{"measure": "D0", "setting": "all", "a": "nominal", "b": "static", "direction": "less"}]
    res = study_folder(
        tmp_path,
        {"good": good, "bad": bad},
        claims,
        explore=[{"measure": "D10", "setting": "all", "a": "nominal", "b": "dynamic", "direction": "less"}],
    )
    rows = res.lines["within_registered"]
    assert rows[0] == "| setting | D0 nominal < static |"
    assert rows[2] == f"| good | shown ({2 * 2.0**-8:.2g}) |" and rows[3] == "| bad | **not shown** (1) |"
    assert res.lines["within_explored"][2] == f"| good | {2.0**-8:.2g} |"


def test_the_ablations_settings_change_one_part_each_at_the_papers_size():
    study = spec.get_study("ablation")
    paper = load_config("paper").to_dict()
    parts = {
        "no_look": {"look"},
        "no_detail": {"texture_detail"},
        "no_shading": {"shading"},
        "static_base_room": {"static_base"},
        "defaults": set(),
        "before": {"look", "texture_detail", "shading", "static_base"},
    }
    for label, changed in parts.items():
        cfg = study.config(label).to_dict()
        assert {k for k in cfg if cfg[k] != paper[k]} - {"n_runs", "precision"} == changed, label
        assert cfg["precision"] == "bfloat16"  # the committed runs', on any CPU
        assert (cfg["n_rooms"], cfg["n_transitions"], cfg["n_epochs"], cfg["n_runs"]) == (10, 10_000, 50, 8)


@pytest.mark.slow
def test_the_robustness_variants_change_one_knob_at_the_papers_size():
    study = spec.get_study("robustness")
    assert {"robust_dim_h2", "robust_dim_h4", "robust_dim_h6", "robust_dim_h10"} <= set(study.settings)
    for label in study.settings:
        cfg = study.config(label)
        assert (cfg.n_rooms, cfg.n_transitions, cfg.n_epochs, cfg.n_runs) == (10, 10_000, 50, 10), label


def test_a_study_names_only_known_tables_and_measures_for_its_figure(tmp_path):
    from mjx_space.config import ConfigError

    for changes, needle in (
        ({"tables": ["nothing"]}, "tables must be a list of changes"),
        ({"figure": ["D7"]}, "figure: unknown measure 'D7'"),
        ({"figure": ["hdist_D0@elsewhere"]}, "figure: unknown measure"),
    ):
        entry = {
            "baseline": "tiny",
            "runs": 2,
            "settings": {"a": {}, "b": {"dim_h": 4}},
            "claims": [{"measure": "D0", "a": "b/nominal", "b": "a/nominal", "direction": "less"}],
            **changes,
        }
        path = tmp_path / "my.yaml"
        path.write_text(yaml.safe_dump({"experiments": {"tiny": {**TINY, "n_runs": 2}}, "studies": {"demo": entry}}))
        with pytest.raises(ConfigError, match=needle):
            spec.get_study("demo", path)
    assert study_tables.INTRO.keys() == spec.TABLES.keys()


def test_a_claim_between_two_measures_of_one_side_pairs_them_run_by_run(tmp_path):
    """measure_b reads side b's values of another measure: D0 against D10 of the same runs, numpy's sign and ranks."""
    from scipy.stats import wilcoxon

    runs = {"defaults": synthetic(0.0, True, 0)}
    claim = {"measure": "D10", "measure_b": "D0", "a": "defaults/nominal", "b": "defaults/nominal", "direction": "less"}
    out = study_folder(tmp_path, runs, [claim])
    (test,) = out.report["claims"]
    assert test["label"] == "D10 defaults/nominal < D0 defaults/nominal"
    assert test["measure_b"] == "D0"
    assert test["registration"].startswith("registered") and "warning" not in test["registration"]
    d0 = np.array([r["D0"] for r in runs["defaults"] if r["mode"] == "nominal"])
    d10 = np.array([r["D10"] for r in runs["defaults"] if r["mode"] == "nominal"])
    assert test["p"] == pytest.approx(wilcoxon(d10 - d0, alternative="less").pvalue)
    plain = dict(claim)
    plain.pop("measure_b")
    for name, bad, needle in (
        ("again", plain, "compares a side with itself"),
        ("third", claim | {"measure_b": "D0_nowhere"}, "unknown measure 'D0_nowhere'"),
    ):
        (tmp_path / name).mkdir()
        with pytest.raises(Exception, match=needle):
            study_folder(tmp_path / name, runs, [bad])


def test_study_png_draws_every_tested_claim_ratios_on_a_log_axis_and_differences_on_a_linear_one(tmp_path, monkeypatch):
    """The controls' report has RSA claims whose estimate is a difference (negative medians): none is left out."""
    import matplotlib.pyplot as plt

    from mjx_space.study import figures

    report = json.loads((Path(__file__).parent.parent / "docs" / "controls" / "report.json").read_text())
    drawn = {}
    monkeypatch.setattr(figures, "save", lambda fig, path: drawn.setdefault("fig", fig))
    figures.claims_figure(report, tmp_path / "study.png")
    axes = drawn["fig"].axes
    tested = [t for t in report["claims"] + report["explore"] if "hl" in t]
    kinds = {t["estimate"] for t in tested}
    assert kinds == {"log_ratio", "difference"} and len(axes) == 2
    labels = [[x.get_text() for x in ax.get_yticklabels()] for ax in axes]
    assert sorted(labels[0] + labels[1]) == sorted(t["label"] for t in tested)
    assert axes[0].get_xscale() == "log" and axes[1].get_xscale() == "linear"
    for t in (t for t in tested if t["estimate"] == "difference"):
        y = len(labels[1]) - 1 - list(reversed(labels[1])).index(t["label"])
        dots = [ln for ln in axes[1].get_lines() if ln.get_marker() == "o" and ln.get_ydata()[0] == y]
        assert dots and np.isclose(dots[0].get_xdata()[0], t["hl"])
    plt.close(drawn["fig"])
