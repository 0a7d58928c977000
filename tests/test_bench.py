"""The bench's projection of a sweep: every stage measured, the total their sum, bad names refused."""

import json

import pytest

from mjx_space.bench import main


def test_projection_of_smoke_adds_up(capsys):
    assert main(["--project", "smoke", "--json"]) == 0
    p = json.loads(capsys.readouterr().out)
    assert p["groups"] == 1 and p["runs_per_group"] >= 1
    s, total = p["seconds"], p["projected_s"]
    assert all(s[k] > 0 for k in ("data", "epoch", "metric"))
    assert total["train"] == pytest.approx(2 * s["epoch"], abs=0.1)  # smoke has 2 epochs
    assert total["total"] == pytest.approx(total["compile"] + total["data"] + total["train"] + total["metric"], abs=0.3)
    samples = p["runs_per_group"] * 3 * (512 // 64) * 64  # runs x modes x steps x batch of one smoke epoch
    assert p["train_samples_per_s"] == pytest.approx(samples / s["epoch"], rel=0.05)


def test_projection_of_unknown_experiment_is_refused(capsys):
    assert main(["--project", "nope"]) == 2
    assert "available" in capsys.readouterr().err
