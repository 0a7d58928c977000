"""`python -m mjx_space.study NAME --publish FROM --out DIR`: only complete settings are copied, every file but the
checkpoints byte for byte, a published setting is never overwritten, another run's folder is refused before anything
is written, and a study published from its folder reports the committed numbers."""

import filecmp
import json
import shutil
from pathlib import Path

import pytest
import yaml
from toys import TOY

from mjx_space.config import ConfigError
from mjx_space.shape import RUNS_H
from mjx_space.study import registration, spec
from mjx_space.study.__main__ import main as study_main
from mjx_space.study.publish import publish

ROOT = Path(__file__).parent.parent


@pytest.fixture
def running(tmp_path: Path) -> tuple[spec.Study, Path]:
    """A study of four settings as its running folder holds them mid-way: `done` (results, runs' h, a figure, its
    checkpoints and lock), `dying` (results, but the process died before the runs' h), `going` (checkpoints only),
    `new` (nothing)."""
    settings = {"done": {}, "dying": {"dim_h": 4}, "going": {"dim_h": 5}, "new": {"dim_h": 6}}
    study_yaml = {
        "baseline": "toy",
        "runs": 2,
        "settings": settings,
        "claims": [{"measure": "D0", "a": "done/nominal", "b": "dying/nominal", "direction": "less"}],
    }
    path = tmp_path / "my.yaml"
    path.write_text(yaml.safe_dump({"experiments": {"toy": TOY}, "studies": {"demo": study_yaml}}))
    study = spec.get_study("demo", path)
    source = tmp_path / "running"
    registration.register(study, source, ["done", "dying", "going"])
    for label in ("done", "dying"):
        sub = source / label
        (sub / "checkpoints" / "state").mkdir(parents=True)
        (sub / "checkpoints" / "state" / "0.bin").write_bytes(b"\x00" * 64)
        (sub / ".sweep.lock").write_text("1234")
        (sub / "results.json").write_text(json.dumps({"config": study.config(label).to_dict(), "seed": 0, "runs": []}))
        (sub / "embedding.png").write_bytes(bytes(range(256)))
    (source / "done" / RUNS_H).write_bytes(b"h of every run")
    (source / "going" / "checkpoints").mkdir(parents=True)
    (source / "going" / "checkpoints" / "meta.json").write_text(
        json.dumps({"config": study.config("going").to_dict(), "seed": 0})
    )
    return study, source


def test_only_complete_settings_are_copied_without_their_checkpoints(running, tmp_path):
    study, source = running
    out = tmp_path / "docs"
    assert publish(study, source, out) == ["done"]
    assert sorted(p.name for p in out.iterdir()) == ["done", "registration.json"]
    assert sorted(p.name for p in (out / "done").iterdir()) == ["embedding.png", "results.json", RUNS_H]
    assert all(filecmp.cmp(source / "done" / f, out / "done" / f, shallow=False) for f in ("embedding.png", RUNS_H))
    assert (out / "registration.json").read_text() == (source / "registration.json").read_text()
    (out / "done" / "chance.json").write_text("{}")  # written into the published folder later (the emergence rate)
    (source / "dying" / RUNS_H).write_bytes(b"finished now")
    assert publish(study, source, out) == ["dying"]
    assert (out / "done" / "chance.json").exists() and not list(out.glob(".*"))


def test_a_published_setting_with_other_results_is_refused_before_anything_is_copied(running, tmp_path):
    study, source = running
    (source / "dying" / RUNS_H).write_bytes(b"finished")
    out = tmp_path / "docs"
    (out / "dying").mkdir(parents=True)
    (out / "dying" / "results.json").write_text(json.dumps({"runs": [{"D0": 0.5}]}))
    with pytest.raises(ConfigError, match=r"dying: holds other results than .*running/dying"):
        publish(study, source, out)
    assert sorted(p.name for p in out.iterdir()) == ["dying"]


def test_another_runs_registration_or_study_and_the_same_folder_are_refused(running, tmp_path):
    study, source = running
    out = tmp_path / "docs"
    out.mkdir()
    reg = json.loads((source / "registration.json").read_text())
    (out / "registration.json").write_text(json.dumps(reg | {"first_run_at": "2020-01-01T00:00:00+00:00"}))
    with pytest.raises(ConfigError, match="another run of 'demo'"):
        publish(study, source, out)
    (out / "registration.json").write_text(json.dumps(reg | {"study": "other"}))
    with pytest.raises(ConfigError, match="registration is study 'other''s"):
        publish(study, source, out)
    with pytest.raises(ConfigError, match="the same folder as --out"):
        publish(study, source, source)
    with pytest.raises(ConfigError, match="no registration.json there"):
        publish(study, source / "done", tmp_path / "elsewhere")
    shutil.rmtree(source / "done")
    with pytest.raises(ConfigError, match="no setting of study 'demo' has finished there yet"):
        publish(study, source, tmp_path / "elsewhere")
    assert not (tmp_path / "elsewhere").exists()


@pytest.mark.slow  # the report and its figures of two 20-run settings: about 10 s alone, 37 s beside a study
def test_a_study_published_from_its_folder_reports_the_committed_numbers(tmp_path, capsys):
    """The committed lifetime_continued, published as if it were the running folder: its files copied whole, and the
    report written from them says what the committed report says."""
    committed = ROOT / "docs" / "lifetime_continued"
    out = tmp_path / "published"
    assert study_main(["lifetime_continued", "--publish", str(committed), "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "same_rooms: published into" in err and "new_rooms: published into" in err
    mine, theirs = (json.loads((d / "report.json").read_text()) for d in (out, committed))
    assert mine["claims"] == theirs["claims"] and mine["explore"] == theirs["explore"]
    for label in ("same_rooms", "new_rooms"):
        assert filecmp.cmp(committed / label / "results.json", out / label / "results.json", shallow=False)
    assert study_main(["lifetime_continued", "--publish", str(committed)]) == 2
    assert "--publish FROM: with --out DIR" in capsys.readouterr().err
