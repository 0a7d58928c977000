"""A study's grid: cells from crossed and zipped axes, labelled by their values, and the tidy CSV of every run."""

import csv
import io
import json

import numpy as np
import pytest
import yaml

from mjx_space.config import ConfigError
from mjx_space.study import registration, spec
from mjx_space.study.analysis import analyse
from mjx_space.study.report import tidy_csv, tidy_rows

TINY = {"n_runs": 2, "n_rooms": 2, "n_transitions": 128, "n_epochs": 2, "batch_size": 64, "grid_n": 3}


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
