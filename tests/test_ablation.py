"""scripts/ablation.py: its settings are valid configs at the paper's size, and its table reads the runs the right way."""

import importlib.util
from pathlib import Path

import numpy as np
from scipy.stats import wilcoxon

from mjx_space.config import MODES, load_config

spec = importlib.util.spec_from_file_location("ablation", Path(__file__).parents[1] / "scripts" / "ablation.py")
ablation = importlib.util.module_from_spec(spec)
spec.loader.exec_module(ablation)


def test_settings_change_one_part_each_at_the_papers_size():
    paper = load_config("paper").to_dict()
    for name, overrides in {**ablation.SETTINGS, **ablation.VARIANTS}.items():
        cfg = ablation.setting_config(name, 8).to_dict()
        changed = {k for k in cfg if cfg[k] != paper[k]} - {"n_runs", "precision"}
        assert changed == set(overrides), name
        assert cfg["precision"] == ablation.PRECISION  # the committed settings', on any CPU
        assert (cfg["n_rooms"], cfg["n_transitions"], cfg["n_epochs"], cfg["n_runs"]) == (10, 10_000, 50, 8)
    assert ablation.SETTINGS["before"] == {"look": "plain", "texture_detail": 0.0, "shading": "phong", "static_base": "room"}


def synthetic(shift: float, flat: bool, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    runs = []
    for run in range(8):
        for mode, d0 in zip(MODES, (0.007, 0.02, 0.04)):
            sv = [500.0, 400.0, 8.0 if flat else 200.0]
            runs.append({"run": run, "mode": mode, "D0": d0 + shift * (run + 1) + 1e-4 * rng.random(),
                         "D10": d0 / 5 + 1e-5 * rng.random(), "sv_h": sv})
    return {"runs": runs}


def test_table_pairs_runs_against_the_defaults_and_counts_flat_sheets():
    results = {"defaults": synthetic(0.0, True, 0), "no_look": synthetic(0.001, False, 1)}
    rows, md = ablation.table(results)
    row = next(r for r in rows if r["setting"] == "no_look" and r["mode"] == "static")
    a = np.array([r["D0"] for r in results["no_look"]["runs"] if r["mode"] == "static"])
    b = np.array([r["D0"] for r in results["defaults"]["runs"] if r["mode"] == "static"])
    assert row["D0"]["p_vs_defaults"] == wilcoxon(a, b).pvalue and row["D0"]["p_vs_defaults"] < 0.01
    assert row["D0"]["median_diff_vs_defaults"] == np.median(a - b)
    assert row["flat"] == [0, 8] and next(r for r in rows if r["setting"] == "defaults")["flat"] == [8, 8]
    assert "| without look | static |" in md and "0 of 8" in md and "8 of 8" in md
    effects = md[md.index("| taken out"):]
    assert f"{np.median(a - b):+.4f}" in effects
