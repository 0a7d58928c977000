"""scripts/robustness.py: its variants are valid experiments, and its verdicts read the tests the right way."""

import importlib.util
from pathlib import Path

import numpy as np

from mjx_space.config import load_config
from mjx_space.stats import claim_label, claim_tests, holds

spec = importlib.util.spec_from_file_location("robustness", Path(__file__).parents[1] / "scripts" / "robustness.py")
robustness = importlib.util.module_from_spec(spec)
spec.loader.exec_module(robustness)


def test_variants_are_valid_and_at_the_papers_size():
    names = robustness.variants()
    assert {"robust_dim_h2", "robust_dim_h4", "robust_dim_h6", "robust_dim_h10"} <= set(names)
    for name in names:
        cfg = load_config(name)
        assert (cfg.n_rooms, cfg.n_transitions, cfg.n_epochs) == (10, 10_000, 50) and cfg.n_runs >= 10


def test_verdicts_and_table_from_synthetic_runs():
    rng = np.random.default_rng(0)
    runs = []
    for run in range(10):
        d = {"nominal": (0.01, 0.001), "static": (0.03, 0.001), "dynamic": (0.05, 0.01)}
        for mode, (d0, d10) in d.items():
            runs.append({"run": run, "mode": mode, "D0": d0 * (1 + 0.05 * rng.standard_normal()),
                         "D10": d10 * (1 + 0.05 * rng.standard_normal())})
    tests = {claim_label(t): holds(t) for t in claim_tests(runs)}
    assert tests == {"D0 nominal < static": True, "D0 static < dynamic": True, "D10 nominal < dynamic": True,
                     "D10 static < dynamic": True, "D10 nominal <= 1.25 x static": True}
    flipped = [{**r, "D0": 0.1} if r["mode"] == "nominal" else r for r in runs]
    assert not holds(claim_tests(flipped)[0])
    md = robustness.table({"v": {"runs": runs, "tests": claim_tests(runs)}})
    assert md.count("\n") == 2 and "| v | 10 |" in md and "**not shown" not in md


def test_a_turning_cameras_pose_measures_make_a_second_row():
    runs = [{"run": i, "mode": m, "D0": 0.1, "D10": 0.01, "D0_pose": d, "D10_pose": d / 10}
            for i in range(10) for m, d in (("nominal", 0.01 + 0.001 * i), ("static", 0.03 + 0.001 * i), ("dynamic", 0.05))]
    res = {"experiment": "robust_x", "runs": runs, "tests": claim_tests(runs)}
    pose = robustness.against_pose(res)
    assert [r["D0"] for r in pose["runs"]] == [r["D0_pose"] for r in runs]
    assert {claim_label(t) for t in pose["tests"]} == {
        "D0 nominal < static", "D0 static < dynamic", "D10 nominal < dynamic", "D10 static < dynamic", "D10 nominal <= 1.25 x static"}
    assert robustness.against_pose({"runs": [{k: v for k, v in r.items() if "pose" not in k} for r in runs]}) is None
    md = robustness.table({"robust_x": res, "robust_x (pose)": pose})
    assert md.splitlines()[0].count("|") == 2 + 3 + 5 + 1


def test_verdicts_name_the_changed_keys_and_say_which_claims_fail():
    runs = [{"run": i, "mode": m, "D0": d + 0.001 * i, "D10": d / 10}
            for i in range(10) for m, d in (("nominal", 0.01), ("static", 0.06), ("dynamic", 0.05))]
    config = {"n_runs": 10, "grid_n": 5, "n_joints": 5, "turn_base": False, "look": "reference"}
    res = {"experiment": "robust_x", "config": config, "runs": runs, "tests": claim_tests(runs)}
    other = {**res, "config": {"dim_h": 2, "look": "reference"}, "runs": [{**r, "D0": r["D0"] * 2} for r in runs]}
    other["tests"] = claim_tests(other["runs"])
    rows = robustness.verdicts({"defaults": {**res, "config": {}}, "robust_x": res, "robust_y": other}).splitlines()
    assert rows[0].startswith("| variant | D0 nom < stat | D0 stat < dyn |") and rows[0].endswith("| static D0 |")
    assert rows[2].startswith("| defaults (`paper`, runs 0-9) | yes (0.00098) | **not shown at 10 runs** (1) |")
    assert rows[3].startswith("| `n_joints` 5, `turn_base` false; `dim_h` 2 | yes (0.00098) | **not shown at 10 runs** (1) |")
    assert rows[3].endswith("| 0.065, 0.129 |") and len(rows) == 4
