"""A registration that cannot be bent: a key named twice, another study's folder, a claim edited, added or removed
after its registration, a report of a folder without runs, each setting's own start. Every study here is finished by
hand (each setting's results.json holds synthetic runs of its own config), so nothing trains."""

import json
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from toys import TOY

from mjx_space.config import MODES
from mjx_space.study import local, registration, spec
from mjx_space.study.__main__ import main as study_main
from mjx_space.sweep import main as sweep_main

TINY = TOY | {"n_runs": 8}
CLAIM = {"measure": "D0", "a": "wide/nominal", "b": "default/nominal", "direction": "at_most", "margin": 1.25}
ORDER = {"measure": "D0", "setting": "all", "a": "nominal", "b": "dynamic", "direction": "less"}


def write_study(tmp_path: Path, claims: list[dict]) -> Path:
    """The user's file: one study `demo` of two settings and the given claims."""
    entry = {"baseline": "tiny", "runs": 8, "settings": {"default": {}, "wide": {"dim_h": 4}}, "claims": claims}
    path = tmp_path / "my.yaml"
    path.write_text(yaml.safe_dump({"experiments": {"tiny": TINY}, "studies": {"demo": entry}}, sort_keys=False))
    return path


def finish(tmp_path: Path, path: Path) -> Path:
    """Each setting's results.json: its own config and eight runs per mode whose D0 grows with the mode's index."""
    study, out = spec.get_study("demo", path), tmp_path / "out"
    rng = np.random.default_rng(0)
    for label in study.settings:
        runs = [
            {
                "run": r,
                "mode": m,
                "D0": 0.01 * (1 + i) + 1e-3 * rng.random(),
                "D10": 0.002 * (1 + i),
                "sv_h": [3, 2, 0.1],
            }
            for r in range(8)
            for i, m in enumerate(MODES)
        ]
        (out / label).mkdir(parents=True, exist_ok=True)
        res = {"config": study.config(label).to_dict(), "seed": 0, "runs": runs}
        (out / label / "results.json").write_text(json.dumps(res))
    return out


def report(out: Path) -> dict:
    return json.loads((out / "report.json").read_text())


def test_a_key_named_twice_is_one_line_naming_it_and_both_lines_and_nothing_is_written(tmp_path, capsys):
    path = write_study(tmp_path, [CLAIM])
    text = path.read_text()
    at = text.index("dim_h: 4")
    indent = text[text.rindex("\n", 0, at) + 1 : at]
    twice = text.replace("dim_h: 4", f"dim_h: 4\n{indent}dim_h: 5", 1)  # the wider setting's dim_h given twice
    path.write_text(twice)
    assert study_main(["demo", "--config", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    lines = [i + 1 for i, line in enumerate(twice.splitlines()) if line.strip().startswith("dim_h:")]
    assert err.count("\n") == 0 and f"key 'dim_h' appears twice, at lines {lines[0]} and {lines[1]}" in err
    assert not (tmp_path / "out").exists()
    experiment = tmp_path / "e.yaml"
    experiment.write_text("experiments:\n  tiny:\n    n_runs: 1\n    n_epochs: 1\n  tiny:\n    n_runs: 2\n")
    assert sweep_main(["--config", str(experiment), "--experiment", "tiny", "--out", str(tmp_path / "o")]) == 2
    assert "key 'tiny' appears twice, at lines 2 and 5" in capsys.readouterr().err
    assert (
        sweep_main(["--experiment", "smoke", "--set", "dim_h=3", "--set", "dim_h=4", "--out", str(tmp_path / "o")]) == 2
    )
    assert "key 'dim_h' is set twice" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_a_claim_with_a_key_twice_is_refused(tmp_path, capsys):
    path = write_study(tmp_path, [CLAIM])
    text = path.read_text()
    at = text.index("margin: 1.25")
    indent = " " * (at - text.rindex("\n", 0, at) - 1)
    path.write_text(text.replace("margin: 1.25", f"margin: 1.25\n{indent}margin: 1.1"))
    assert study_main(["demo", "--config", str(path), "--report-only", "--out", str(tmp_path)]) == 2
    assert "key 'margin' appears twice" in capsys.readouterr().err


def test_a_folder_registered_by_another_study_is_refused_and_left_as_it_was(tmp_path, capsys):
    path = write_study(tmp_path, [CLAIM])
    out = finish(tmp_path, path)
    other = {"study": "other", "first_run_at": "2026-01-01T00:00:00+00:00", "started": {}, "claims": []}
    (out / "registration.json").write_text(json.dumps(other))
    for flags in ([], ["--resume"]):
        assert study_main(["demo", "--config", str(path), "--out", str(out), *flags]) == 2
        err = capsys.readouterr().err.strip()
        assert err.count("\n") == 0 and "its registration is study 'other''s, not 'demo''s" in err
    assert json.loads((out / "registration.json").read_text()) == other
    assert not (out / "report.json").exists()


def test_a_settings_checkpoints_of_another_config_are_refused_before_anything_is_registered(tmp_path, capsys):
    path = write_study(tmp_path, [CLAIM])
    meta = tmp_path / "out" / "wide" / "checkpoints" / "meta.json"
    meta.parent.mkdir(parents=True)
    cfg = spec.get_study("demo", path).config("wide").replace(dim_h=6)
    meta.write_text(json.dumps({"experiment": "demo/wide", "config": cfg.to_dict(), "seed": 0}))
    assert study_main(["demo", "--config", str(path), "--out", str(tmp_path / "out"), "--resume"]) == 2
    assert "holds the checkpoints of another config (differs in dim_h)" in capsys.readouterr().err
    assert not (tmp_path / "out" / "registration.json").exists()


def test_an_edited_claim_is_appended_exploratory_and_the_registered_one_stays_in_the_family(tmp_path, capsys):
    path = write_study(tmp_path, [CLAIM, ORDER])
    out = finish(tmp_path, path)
    registration.register(spec.get_study("demo", path), out, ["default", "wide"])
    before = json.loads((out / "registration.json").read_text())
    time.sleep(1.1)  # the registration's times are to the second
    write_study(tmp_path, [dict(CLAIM, margin=1.10), ORDER])
    assert study_main(["demo", "--config", str(path), "--out", str(out), "--resume", "--no-progress"]) == 0
    capsys.readouterr()
    after = json.loads((out / "registration.json").read_text())
    assert after["claims"][: len(before["claims"])] == before["claims"]  # append-only
    (added,) = after["claims"][len(before["claims"]) :]
    assert added["margin"] == 1.10 and added["registered_at"] > before["first_run_at"]
    rep = report(out)
    family = {t["label"]: t for t in rep["claims"]}
    assert "D0 wide/nominal <= 1.25 x default/nominal" in family and rep["family_size"] == 3
    assert (
        "warning: the study's entry now differs from it"
        in family["D0 wide/nominal <= 1.25 x default/nominal"]["registration"]
    )
    explored = {t["label"]: t for t in rep["explore"]}
    assert explored["D0 wide/nominal <= 1.1 x default/nominal"]["verdict"] == "exploratory"
    assert "after its settings had started" in explored["D0 wide/nominal <= 1.1 x default/nominal"]["registration"]
    assert "entry now differs" in (out / "report.md").read_text()


def test_a_removed_registered_claim_is_still_tested_and_an_added_one_is_exploratory(tmp_path, capsys):
    path = write_study(tmp_path, [CLAIM, ORDER])
    out = finish(tmp_path, path)
    registration.register(spec.get_study("demo", path), out, ["default", "wide"])
    time.sleep(1.1)
    added = {"measure": "D10", "a": "wide/nominal", "b": "default/nominal", "direction": "less"}
    write_study(tmp_path, [ORDER, added])
    assert study_main(["demo", "--config", str(path), "--out", str(out), "--resume", "--no-progress"]) == 0
    capsys.readouterr()
    rep = report(out)
    family = {t["label"]: t for t in rep["claims"]}
    removed = family["D0 wide/nominal <= 1.25 x default/nominal"]
    assert "no longer in the study's entry" in removed["registration"] and removed["n"] == 8
    assert rep["family_size"] == 3  # the removed claim and the ordering in each of the two settings
    explored = {t["label"]: t for t in rep["explore"]}
    assert "after its settings had started" in explored["D10 wide/nominal < default/nominal"]["registration"]


def test_report_only_on_a_folder_without_runs_is_one_line_and_writes_nothing(tmp_path, capsys):
    path = write_study(tmp_path, [CLAIM])
    (tmp_path / "empty").mkdir()
    assert study_main(["demo", "--config", str(path), "--out", str(tmp_path / "empty"), "--report-only"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "holds no finished run of study 'demo'" in err
    assert list((tmp_path / "empty").iterdir()) == []


def test_each_setting_starts_at_its_own_time(tmp_path, monkeypatch):
    """The local runner registers a setting's start as it starts it, not the first setting's for all."""
    path = write_study(tmp_path, [CLAIM])
    study = spec.get_study("demo", path)

    def a_second(file, name, label, folder, *args, **kwargs):
        time.sleep(1.1)
        return {"label": label, "ran": True, "seconds": 1.1}

    monkeypatch.setattr(local, "run_setting", a_second)
    local.run_local(study, tmp_path / "out", ["default", "wide"], progress=False)
    started = json.loads((tmp_path / "out" / "registration.json").read_text())["started"]
    assert started["wide"] > started["default"]


@pytest.mark.slow
@pytest.mark.parametrize("flag", [[], ["--resume"]])
def test_a_finished_study_run_again_registers_nothing_new_and_reports_the_same(tmp_path, capsys, flag):
    path = write_study(tmp_path, [CLAIM, ORDER])
    out = finish(tmp_path, path)
    assert study_main(["demo", "--config", str(path), "--out", str(out), *flag]) == 0
    first, reg = report(out), (out / "registration.json").read_text()
    assert study_main(["demo", "--config", str(path), "--out", str(out), *flag]) == 0
    capsys.readouterr()
    assert report(out) == first and (out / "registration.json").read_text() == reg
    assert first["family_size"] == 3 and all("warning" not in t["registration"] for t in first["claims"])


def test_the_report_says_what_each_claim_says_and_the_sizes_below_the_papers(tmp_path, capsys):
    """report.md gives each claim's text, the settings' sizes, and a line saying they are below the paper's."""
    path = write_study(tmp_path, [CLAIM | {"text": "the wide network no worse"}, ORDER])
    out = finish(tmp_path, path)
    assert study_main(["demo", "--config", str(path), "--out", str(out), "--report-only"]) == 0
    md = (out / "report.md").read_text()
    assert "- D0 wide/nominal <= 1.25 x default/nominal: the wide network no worse" in md
    assert "Sizes: 8 runs of 2 rooms x 128 transitions, 2 epochs (every setting)." in md
    assert "Below the paper's (30 runs of 10 rooms x 10,000 transitions, 50 epochs)" in md
