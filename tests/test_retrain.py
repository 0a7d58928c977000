"""`python -m mjx_space.retrain`: the drawn runs trained again, each in its own modes only, give the sweep's numbers."""

import json

import numpy as np
import pytest
from toys import TOY

from mjx_space.config import make_config
from mjx_space.loop import run_sweep
from mjx_space.retrain import main, plan

MODES = ("nominal", "static", "dynamic")


def test_the_plan_trains_each_drawn_run_in_the_modes_it_is_drawn_for_and_nothing_else():
    assert plan({"nominal": 4, "static": 1, "dynamic": 4}, MODES) == [(("nominal", "dynamic"), [4]), (("static",), [1])]
    assert plan({"nominal": 2, "static": 2, "dynamic": 2}, MODES) == [(MODES, [2])]
    assert plan({"nominal": 7, "static": 3, "dynamic": 5}, MODES) == [
        (("nominal",), [7]),
        (("static",), [3]),
        (("dynamic",), [5]),
    ]
    assert plan({"nominal": 1, "static": 0}, ("nominal", "static")) == [(("nominal",), [1]), (("static",), [0])]


@pytest.mark.slow
def test_a_retrain_gives_the_sweeps_own_median_runs(tmp_path, capsys):
    """A toy sweep keeps its median runs' h as it trained every mode of every run together; its retrain, which trains
    each drawn run in its drawn modes alone, gives the same h and D to float32 rounding (measured 1e-7 relative on D0;
    the bound is a thousand times that), and the figures; against a record it does not give, it refuses in one line
    naming the drawn runs off it and within it, and writes nothing."""
    out = tmp_path / "toy"
    run_sweep(make_config(TOY), out, "toy", progress=False, log=lambda *_: None)
    swept = dict(np.load(out / "embedding_median.npz"))
    results = json.loads((out / "results.json").read_text())
    assert main([str(out)]) == 0
    retrained = dict(np.load(out / "embedding_median.npz"))
    assert sorted(retrained) == sorted(swept)
    for key, value in swept.items():
        np.testing.assert_allclose(retrained[key], value, rtol=1e-4, atol=1e-4 * np.abs(value).max(), err_msg=key)
    after = json.loads((out / "results.json").read_text())
    assert after["median_runs"] == results["median_runs"]
    compared = after["median_runs_retrained"]["runs"]
    assert {(int(r), m) for r, modes in compared.items() for m in modes} == {
        (run, mode) for mode, run in results["median_runs"].items()
    }
    for modes in compared.values():
        for d in modes.values():
            assert d["D0"]["ratio"] == pytest.approx(1, abs=1e-4) and d["D10"]["ratio"] == pytest.approx(1, abs=1e-4)
    assert not (out / "median_checkpoints").exists()
    assert "embedding_2d.png" in capsys.readouterr().out

    mode, run = "static", after["median_runs"]["static"]
    for r in after["runs"]:
        if (r["mode"], r["run"]) == (mode, run):
            r["D0"] /= 2  # a record the code no longer gives (still the mode's median: the lower of two)
    (out / "results.json").write_text(json.dumps(after))
    before = {f.name: f.read_bytes() for f in out.iterdir() if f.is_file()}
    assert main([str(out)]) == 1
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip() and "median runs:" not in line]
    assert len(err) == 1 and f"run {run} static: D0 2.000x the recorded" in err[0], err
    others = [f"run {r} {m} 1.000x" for m, r in after["median_runs"].items() if m != mode]
    assert all(o in err[0] for o in others), err
    assert {f.name: f.read_bytes() for f in out.iterdir() if f.is_file()} == before
    assert not (out / "median_checkpoints").exists()
