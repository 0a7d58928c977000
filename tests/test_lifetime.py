"""A world that changes during training (`schedule:`): a schedule of one world twice is the run without one, bit for
bit; a phase's world changes its pictures and not its motor draws; Adam starts over where a phase says so; a run stopped
in the second world resumes to the same numbers; a bad schedule is one line and exit 2, nothing written."""

import hashlib
import json
import subprocess
import sys

import jax
import numpy as np
import optax
import pytest

from mjx_space import lifetime
from mjx_space.checkpoints import Checkpoints
from mjx_space.config import ConfigError, make_config
from mjx_space.loop import run_sweep
from mjx_space.run import run_key
from mjx_space.train import make_train

TINY = {
    "n_runs": 2,
    "n_rooms": 2,
    "n_transitions": 128,
    "n_epochs": 8,
    "batch_size": 64,
    "chunk_epochs": 2,
    "grid_n": 3,
    "n_alphas": 3,
    "precision": "float32",
    "modes": ["nominal"],
}
SWITCH = [{"epochs": 4}, {"epochs": 4, "set": {"look": "plain"}, "restart_lr": True}]


def sweep(tmp_path, name: str, **changes) -> dict:
    return run_sweep(make_config({**TINY, **changes}), tmp_path / name, name, progress=False, log=lambda *_: None)


def numbers(res: dict) -> list:
    return [(r["run"], r["mode"], r["D0"], r["D10"], r["losses"], r["sv_h"]) for r in res["runs"]]


@pytest.mark.slow
def test_one_world_twice_is_the_run_without_a_schedule_and_its_path_ends_at_the_runs_d(tmp_path):
    plain = sweep(tmp_path, "plain")
    twice = sweep(tmp_path, "twice", schedule=[{"epochs": 4}, {"epochs": 4}])
    assert numbers(plain) == numbers(twice)  # other chunk boundaries (2, 4, 5, 6, 7, 8), the same numbers
    for r in twice["runs"]:
        assert r["path_epochs"] == [2, 4, 5, 6, 7, 8] and r["path_D0"][-1] == pytest.approx(r["D0"], rel=1e-6)
        assert r["D0_after_switch"] == max(r["path_D0"][2:]) and r["D0_at_switch"] == r["path_D0"][1]
    switched = sweep(tmp_path, "switched", schedule=SWITCH)
    for a, b in zip(twice["runs"], switched["runs"]):
        assert a["path_D0"][:2] == b["path_D0"][:2]  # the same first world
        assert a["D0"] != b["D0"] and b["drift_D0"] > 0
    with np.load(tmp_path / "switched" / lifetime.PATH_RUN0) as z:
        assert list(z["epochs"]) == [2, 4, 5, 6, 7, 8] and int(z["switch"]) == 4 and z["nominal"].shape == (6, 81, 3)
    assert (tmp_path / "switched" / "path.png").stat().st_size > 10_000 and not (
        tmp_path / "plain" / "path.png"
    ).exists()


def test_the_path_figure_maps_h_onto_p_by_the_affine_fit():
    """An invertible affine image of the positions maps back onto them exactly (numpy's own least squares aside)."""
    from mjx_space.plots import _onto_p

    rng = np.random.default_rng(0)
    p = rng.uniform(-1.5, 1.5, size=(200, 2))
    h = p @ rng.normal(size=(2, 3)) + rng.normal(size=3)
    np.testing.assert_allclose(_onto_p(h, p), p, atol=1e-9)


@pytest.mark.slow
def test_a_phases_world_changes_the_pictures_and_not_the_motor_draws():
    cfg = make_config({**TINY, "schedule": SWITCH})
    parts = lifetime.segments(cfg)
    assert [(s.start, s.end, s.restart) for s in parts] == [(0, 4, False), (4, 8, True)]
    key = run_key(0, 1)
    first, second = make_train(parts[0].data).data(key), make_train(parts[1].data).data(key)
    np.testing.assert_array_equal(first.m_t, second.m_t)
    np.testing.assert_array_equal(first.m_tp1, second.m_tp1)
    assert np.mean(first.s_t != second.s_t) > 0.5


@pytest.mark.slow
def test_adam_starts_over_with_a_learning_rate_that_decays_over_the_phase():
    """The restarted phase's optimiser: lr at its first step, lr x lr_final_ratio after its 4 epochs (optax's closed
    form:
    exponential decay by epochs), and a restart sets Adam's step count and moments to zero."""
    cfg = make_config({**TINY, "schedule": SWITCH})
    whole, phase = make_train(cfg), make_train(lifetime.segments(cfg)[1].optimiser)
    steps = whole.steps_per_epoch
    assert float(whole.parts.schedule(4 * steps)) == pytest.approx(cfg.lr * cfg.lr_final_ratio**0.5)
    assert float(phase.parts.schedule(0)) == pytest.approx(cfg.lr)
    assert float(phase.parts.schedule(4 * steps)) == pytest.approx(cfg.lr * cfg.lr_final_ratio)
    from mjx_space.run import Program

    n = jax.device_count()
    prog = Program(lifetime.segments(cfg)[1].optimiser, n)
    keys = prog.keys(list(range(n)), 0)
    state, _ = prog.chunk(1)((prog.start(keys), prog.data(keys)))
    counts = [x for x in jax.tree.leaves(state.opt_state) if np.asarray(x).dtype == np.int32]
    assert all(np.all(np.asarray(c) == steps) for c in counts)
    fresh = prog.restart(state)
    adam = [
        s
        for s in jax.tree.leaves(fresh.opt_state, is_leaf=lambda x: isinstance(x, optax.ScaleByAdamState))
        if isinstance(s, optax.ScaleByAdamState)
    ][0]
    assert np.all(np.asarray(adam.count) == 0)
    assert all(np.all(np.asarray(x) == 0) for x in jax.tree.leaves((adam.mu, adam.nu)))
    jax.tree.map(np.testing.assert_array_equal, fresh.params, state.params)


@pytest.mark.slow
def test_a_run_stopped_in_the_second_world_resumes_to_the_same_numbers(tmp_path, monkeypatch):
    ref = sweep(tmp_path, "ref", schedule=SWITCH)
    save = Checkpoints.save

    def stop_after_epoch_5(self, g, epoch, tree):
        save(self, g, epoch, tree)
        if g == 0 and epoch == 5:
            raise KeyboardInterrupt

    monkeypatch.setattr(Checkpoints, "save", stop_after_epoch_5)
    cfg = make_config({**TINY, "schedule": SWITCH})
    with pytest.raises(KeyboardInterrupt):
        run_sweep(cfg, tmp_path / "cut", "ref", progress=False, log=lambda *_: None)
    monkeypatch.setattr(Checkpoints, "save", save)
    resumed = run_sweep(cfg, tmp_path / "cut", "ref", resume=True, progress=False, log=lambda *_: None)
    assert numbers(resumed) == numbers(ref)
    assert [r["path_D0"] for r in resumed["runs"]] == [r["path_D0"] for r in ref["runs"]]
    assert [r["drift_D0"] for r in resumed["runs"]] == [r["drift_D0"] for r in ref["runs"]]


BAD = [
    ([{"epochs": 3}, {"epochs": 4}], "add up to 7, not n_epochs 8"),
    ([{"epochs": 4}, {"epochs": 4, "set": {"dim_h": 4}}], "sets 'dim_h', not a world key"),
    ([{"epochs": 4}, {"epochs": 4, "set": {"world": "nowhere"}}], "phase 2: set: key 'world'"),
    ([{"epochs": 4}, {"epochs": 4, "sett": {}}], "unknown key 'schedule[1].sett'"),
    ([{"epochs": 4}, {"epochs": 4, "set": {"look": "dark"}}], "phase 2: set: key 'look'"),
]


@pytest.mark.parametrize("schedule,needle", BAD, ids=[b[1][:24] for b in BAD])
def test_a_bad_schedule_is_one_line(schedule, needle):
    with pytest.raises(ConfigError, match=needle.replace("[", r"\[").replace("]", r"\]").replace(".", r"\.")):
        make_config({**TINY, "schedule": schedule})


@pytest.mark.slow
def test_a_bad_schedule_on_the_command_line_is_exit_2_and_nothing_written(tmp_path):
    path = tmp_path / "my.yaml"
    path.write_text(json.dumps({"experiments": {"bad": {**TINY, "schedule": BAD[2][0]}}}))
    out = tmp_path / "out"
    done = subprocess.run(
        [sys.executable, "-m", "mjx_space.sweep", "--experiment", "bad", "--config", str(path), "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 2 and len(done.stderr.strip().splitlines()) == 1 and "phase 2" in done.stderr
    assert not out.exists()


@pytest.mark.slow  # its pre-run check traces and compiles the body's kinematics
def test_resume_refuses_a_body_file_changed_since_its_checkpoints(tmp_path, monkeypatch):
    """A sweep records the sha256 of its body's MJCF file with its identity, before anything is compiled; resumed after
    the file changed, it is refused in one line (the sweep is stopped where its programs would be built: the refusal
    comes first, so nothing here compiles)."""
    import shutil

    from mjx_space import loop
    from mjx_space.body import mjcf_path

    xml = tmp_path / "arm.xml"
    shutil.copy(mjcf_path("package:mjx_space/bodies/vertical_arm.xml"), xml)
    cfg = make_config(
        {
            **TINY,
            "body": {
                "mjcf": str(xml),
                "sensor": "sensor",
                "joints": ["theta1", "theta2", "theta3"],
                "ranges": [[-2.5, 2.5], [-1, 1], [-1, 1]],
            },
        }
    )

    def stop(*_):
        raise KeyboardInterrupt

    monkeypatch.setattr(loop, "program", stop)
    with pytest.raises(KeyboardInterrupt):
        run_sweep(cfg, tmp_path / "out", "arm", progress=False, log=lambda *_: None)
    meta = json.loads((tmp_path / "out" / "checkpoints" / "meta.json").read_text())
    assert list(meta["sources"]["body"].values()) == [hashlib.sha256(xml.read_bytes()).hexdigest()]
    with pytest.raises(KeyboardInterrupt):  # the same file: resuming goes on to build its programs
        run_sweep(cfg, tmp_path / "out", "arm", resume=True, progress=False, log=lambda *_: None)
    xml.write_text(xml.read_text().replace("<mujoco", "<!-- edited -->\n<mujoco", 1))
    with pytest.raises(ConfigError, match="arm.xml changed since these checkpoints were written"):
        run_sweep(cfg, tmp_path / "out", "arm", resume=True, progress=False, log=lambda *_: None)


@pytest.mark.slow
def test_a_lifetime_study_draws_h_through_the_switch_in_every_setting(tmp_path):
    """The study's report writes path.png from the settings' path_run0.npz, and it says which settings it drew."""
    import yaml

    from mjx_space.study.__main__ import main as study_main

    life = {
        "baseline": "tiny",
        "runs": 2,
        "settings": {
            "same": {"schedule": [{"epochs": 4}, {"epochs": 4, "restart_lr": True}]},
            "plain": {"schedule": SWITCH},
        },
        "claims": [
            {"measure": "drift_D0", "a": "plain/nominal", "b": "same/nominal", "direction": "at_most", "margin": 1.25}
        ],
    }
    path = tmp_path / "my.yaml"
    path.write_text(yaml.safe_dump({"experiments": {"tiny": {**TINY, "n_runs": 2}}, "studies": {"life": life}}))
    assert study_main(["life", "--config", str(path), "--out", str(tmp_path / "out"), "--no-progress"]) == 0
    assert (tmp_path / "out" / "path.png").stat().st_size > 20_000
    for label in ("same", "plain"):
        assert (tmp_path / "out" / label / "path.png").exists()
