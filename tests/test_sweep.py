"""The sweep end to end on `smoke` settings: outputs, determinism, resume after SIGKILL or from a damaged checkpoint,
divergence."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import jax
import numpy as np
import pytest
from toys import TOY

from mjx_space.checkpoints import Checkpoints
from mjx_space.config import make_config
from mjx_space.devices import cpu_info, precision_for
from mjx_space.experiments import load_config
from mjx_space.ledger import Ledger
from mjx_space.loop import Diverged, run_sweep
from mjx_space.sweep import main

SMOKE = load_config("smoke")


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    out = tmp_path_factory.mktemp("smoke")
    return out, run_sweep(SMOKE, out, "smoke", seed=0, progress=False, log=lambda *_: None)


@pytest.fixture(scope="module")
def smoke_f32(tmp_path_factory):
    """smoke in float32: bfloat16 products round differently when XLA fuses programs of other shapes."""
    out = tmp_path_factory.mktemp("smoke_f32")
    return out, run_sweep(SMOKE.replace(precision="float32"), out, "smoke", seed=0, progress=False, log=lambda *_: None)


def numbers(results):
    return [(r["run"], r["mode"], r["D0"], r["D10"], r["losses"]) for r in results["runs"]]


@pytest.mark.slow
def test_outputs(smoke):
    out, res = smoke
    for name in (
        "results.json",
        "results.csv",
        "dissimilarity.png",
        "embedding.png",
        "embedding_2d.png",
        "profiles.png",
        "spectra.png",
        "distances.png",
    ):
        assert (out / name).stat().st_size > 0
    on_disk = json.loads((out / "results.json").read_text())
    for key in ("experiment", "config", "seed", "versions", "timings_s", "runs", "summary", "tests", "devices"):
        assert key in on_disk
    assert on_disk["xla_flags"] == os.environ.get("XLA_FLAGS", "")  # the flags use_cpu_cores wrote, for the record
    assert on_disk["cpu"] == cpu_info()["model"] and on_disk["cpu_flags"] == cpu_info()["flags"]
    assert (
        on_disk["precision"] == on_disk["config"]["precision"] == precision_for(SMOKE.precision)
    )  # auto, resolved here
    assert {(r["run"], r["mode"]) for r in on_disk["runs"]} == {(i, m) for i in range(2) for m in SMOKE.modes}
    assert set(on_disk["summary"]) == set(SMOKE.modes)
    assert len((out / "results.csv").read_text().splitlines()) == 1 + 2 * 3
    assert not list(out.glob(".*tmp*"))


@pytest.mark.slow
def test_figure_2b_draws_each_modes_median_run(smoke):
    """embedding_median.npz holds, per mode, the run whose D0 is the (lower) median, as every run's own file has it."""
    out, res = smoke
    with np.load(out / "embedding_median.npz") as z:
        median = {k: z[k] for k in z.files}
    for mode in SMOKE.modes:
        d0 = {r["run"]: r["D0"] for r in res["runs"] if r["mode"] == mode}
        expected = sorted(d0, key=lambda run: (d0[run], run))[(len(d0) - 1) // 2]
        assert int(median[f"run_{mode}"]) == res["median_runs"][mode] == expected
        with np.load(out / "checkpoints" / "embeddings" / f"run_{expected}.npz") as z:
            np.testing.assert_array_equal(median[mode], z[mode])
            np.testing.assert_array_equal(median[f"q_{mode}"], z[f"q_{mode}"])
            np.testing.assert_array_equal(median["p"], z["p"])
    with np.load(out / "embedding_run0.npz") as a, np.load(out / "checkpoints" / "embeddings" / "run_0.npz") as b:
        assert a.files == b.files and all(np.array_equal(a[k], b[k]) for k in a.files)


DATA = Path(__file__).parent / "data"
CPUS = ("xeon_amx", "epyc_zen3")  # the CPUs whose smoke numbers are recorded in tests/data

# How far a CPU's trained numbers may be from each recorded CPU's, relative. Measured: the Xeon (AVX-512, AMX)
# and the EPYC (Zen 3, AVX2) differ by at most 0.57% in D0, 2.9% in D10, 2.1e-4 in the final loss (12 run-modes
# over the two recorded settings; on one CPU the same code gives the same numbers bit for bit). The tolerances are
# about 2.5x, 2x and 5x that: wide enough for a third x86-64 CPU, far below the 5-15% between two runs' numbers.
TRAINED_REL = {"D0": 0.015, "D10": 0.06, "final_loss": 1e-3}


@pytest.mark.slow
@pytest.mark.parametrize("setting", ["smoke_seed0", "smoke_seed0_reference_look"])
def test_smoke_gives_the_numbers_recorded_on_every_cpu(smoke, tmp_path, setting):
    """A smoke sweep's D0, D10 and final loss are within TRAINED_REL of those recorded on each CPU we know (a
    refactoring that changes behaviour moves them further; the exact part is test_smoke_is_made_of_what_was_recorded).

    smoke_seed0 holds the numbers of the earlier look (plain, no detail, Phong, one static base per room),
    recorded before the reference look existed: the look's keys leave that world untouched.
    """
    recorded = {cpu: json.loads((DATA / f"{setting}.{cpu}.json").read_text()) for cpu in CPUS}
    configs = {json.dumps(r["config"], sort_keys=True) for r in recorded.values()}
    assert len(configs) == 1, "the CPUs' records are of different settings"
    cfg = make_config({**SMOKE.to_dict(), **recorded[CPUS[0]]["config"]})
    ran = SMOKE.replace(precision=precision_for(SMOKE.precision))
    res = smoke[1] if cfg == ran else run_sweep(cfg, tmp_path, "smoke", seed=0, progress=False, log=lambda *_: None)
    got = {(r["run"], r["mode"]): r for r in res["runs"]}
    for cpu, rec in recorded.items():
        for want in rec["runs"]:
            r = got[want["run"], want["mode"]]
            for key, rel in TRAINED_REL.items():
                assert r[key] == pytest.approx(want[key], rel=rel), (cpu, want["run"], want["mode"], key)


@pytest.mark.slow
def test_smoke_gives_this_cpus_recorded_numbers_bit_for_bit(smoke):
    """On the CPU that recorded tests/data/golden (tests/golden.py), smoke's D0, D10 and final loss are bit-equal."""
    import golden

    if not golden.path().is_file():
        pytest.skip(f"no golden record for this CPU ({golden.path().name})")
    assert golden.smoke_numbers(smoke[1]) == json.loads(golden.path().read_text())["smoke"]


def test_the_cpus_records_are_as_close_as_the_tolerance_says():
    """The recorded CPUs' numbers are within half of TRAINED_REL of each other: the margin the tolerance claims."""
    for setting in ("smoke_seed0", "smoke_seed0_reference_look"):
        a, b = (
            {(r["run"], r["mode"]): r for r in json.loads((DATA / f"{setting}.{cpu}.json").read_text())["runs"]}
            for cpu in CPUS
        )
        for k, r in a.items():
            for key, rel in TRAINED_REL.items():
                assert b[k][key] == pytest.approx(r[key], rel=rel / 2), (setting, k, key)


@pytest.mark.slow
def test_smoke_is_made_of_what_was_recorded():
    """Run 0 of smoke (seed 0) before training: the same motor draws, grid and object colours exactly; hops, rooms and
    initial weights to float32 rounding; positions, pixels and the first batch's loss as tightly as the arithmetic
    allows.

    Tolerances measured on the EPYC between its AVX2 code and XLA's code without FMA (`--xla_cpu_max_isa=AVX`,
    the largest change of arithmetic we can make on one machine): hops, rooms 2.4e-7 m (or rad), weights 3e-8,
    positions 2.4e-7 m (the bounds: 4x these), one pixel value in 73,728 one level apart (the bound: 0.1%, 74
    values), the first loss 7e-7 relative (the bound, 1e-4, allows products summed in another order: AMX's
    bfloat16). A change of behaviour (another key, draw, range, scale or camera) moves these by far more.
    """
    import fingerprint as fp

    want = dict(np.load(DATA / "fingerprint_smoke_seed0.epyc_zen3.npz"))
    got = fp.fingerprint(make_config({**SMOKE.to_dict(), **json.loads(str(want["config"]))}))
    d = fp.compare(want, got)
    for key in ("m_t", "m_tp1", "grid_m", "room_colour"):
        assert d[key] == 0, key
    for key in ("base_t", "base_tp1", "room_centre", "room_yaw", "room_floor", "room_wall"):
        np.testing.assert_allclose(got[key], want[key], rtol=0, atol=1e-6, err_msg=key)
    np.testing.assert_allclose(got["params"], want["params"], rtol=0, atol=1.2e-7)
    assert max(d["p_t"], d["p_tp1"], d["grid_p"]) < 1e-6
    assert max(d["s_t_share"], d["s_tp1_share"]) < 1e-3 and d["first_loss"] < 1e-4


@pytest.mark.slow
def test_one_definition_of_a_run_the_whole_program_gives_the_sweeps_numbers(smoke_f32):
    """`experiment(key)` (data, training, metric as one jit-compiled program) = the sweep's chunked, sharded run."""
    import jax

    from mjx_space.run import run_key
    from mjx_space.train import make_train

    cfg = SMOKE.replace(precision="float32")
    _, res = smoke_f32
    by_run = {(r["run"], r["mode"]): r for r in res["runs"]}
    losses, metrics = jax.jit(make_train(cfg).experiment)(run_key(0, 1))
    for j, mode in enumerate(cfg.modes):
        rec, other = by_run[1, mode], by_run[0, mode]
        assert abs(other["D0"] / rec["D0"] - 1) > 1e-2  # another key: far apart
        assert float(metrics["D0"][j]) == pytest.approx(rec["D0"], rel=1e-4)
        assert float(metrics["D10"][j]) == pytest.approx(rec["D10"], rel=1e-4)
        np.testing.assert_allclose(np.asarray(losses[j]), rec["losses"], rtol=1e-4)


@pytest.mark.slow
def test_same_seed_same_numbers_other_seed_other(smoke, tmp_path):
    _, res = smoke
    again = run_sweep(SMOKE, tmp_path / "a", "smoke", seed=0, progress=False, log=lambda *_: None)
    assert numbers(again) == numbers(res)
    other = run_sweep(SMOKE, tmp_path / "b", "smoke", seed=1, progress=False, log=lambda *_: None)
    assert [r["D0"] for r in other["runs"]] != [r["D0"] for r in res["runs"]]


@pytest.mark.slow
def test_results_do_not_depend_on_grouping(smoke_f32, tmp_path):
    """Groups of 4 (two runs and two copies, two runs vmapped per device) give the numbers of groups of 2."""
    _, res = smoke_f32
    padded = SMOKE.replace(precision="float32", runs_per_step=4)
    alone = run_sweep(padded, tmp_path / "c", "smoke", seed=0, progress=False, log=lambda *_: None)
    for a, b in zip(numbers(alone), numbers(res), strict=True):
        assert a[:2] == b[:2]
        assert a[2] == pytest.approx(b[2], rel=1e-4) and a[3] == pytest.approx(b[3], rel=1e-4)


def _smoke_in_subprocess(out: Path, env: dict, extra: tuple[str, ...] = ()) -> subprocess.Popen:
    env = {k: v for k, v in os.environ.items() if k not in ("XLA_FLAGS", "MJX_SPACE_CPU_DEVICES")} | env
    cmd = [sys.executable, "-m", "mjx_space.sweep", "--experiment", "smoke", "--no-progress", "--out", str(out), *extra]
    return subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _finish(proc: subprocess.Popen) -> None:
    stdout, stderr = proc.communicate(timeout=600)
    assert proc.returncode == 0, stderr


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.slow
def test_two_devices_and_two_processes_give_the_numbers_of_one_device(tmp_path, smoke):
    """The runs axis sharded over 2 XLA devices, or over 2 processes joined by jax.distributed, changes no number beyond
    rounding. Two devices: the module's smoke sweep, run in this process on the suite's devices where there are two.

    Not bit for bit: one device runs the same per-run program with other threading. Measured over
    seeds 0-4 (docs/distributed.md): D differs by up to 0.66%, losses by up to 6.5e-5 (relative);
    the bounds here are three times that.
    """
    two = smoke[0]
    if len(jax.devices()) != 2:  # more cores than two: the two-device sweep in a subprocess of its own
        two = tmp_path / "two"
        _finish(_smoke_in_subprocess(two, {"MJX_SPACE_CPU_DEVICES": "2"}))
    _finish(_smoke_in_subprocess(tmp_path / "one", {"MJX_SPACE_CPU_DEVICES": "1"}))
    port = _free_port()
    procs = [
        _smoke_in_subprocess(
            tmp_path / "procs",
            {"MJX_SPACE_CPU_DEVICES": "1"},
            ("--coordinator", f"127.0.0.1:{port}", "--num-processes", "2", "--process-id", str(i)),
        )
        for i in range(2)
    ]
    for p in procs:
        _finish(p)
    ref = json.loads((tmp_path / "one" / "results.json").read_text())
    assert ref["devices"] == 1
    for name, devices in (("two", 2), ("procs", 2)):
        res = json.loads(((two if name == "two" else tmp_path / name) / "results.json").read_text())
        assert res["devices"] == devices
        assert res["processes"] == (2 if name == "procs" else 1)
        for a, b in zip(numbers(ref), numbers(res), strict=True):
            assert a[:2] == b[:2]
            assert a[2] == pytest.approx(b[2], rel=0.02) and a[3] == pytest.approx(b[3], rel=0.02)
            assert a[4] == pytest.approx(b[4], rel=3e-4)


@pytest.mark.slow
def test_a_second_sweep_on_the_same_out_is_refused_and_the_first_finishes(tmp_path, capsys):
    out = tmp_path / "shared"
    first = _smoke_in_subprocess(out, {})
    deadline = time.time() + 300
    while not (out / ".sweep.lock").exists() and first.poll() is None and time.time() < deadline:
        time.sleep(0.05)
    assert (out / ".sweep.lock").exists(), "the first sweep never took the lock"
    capsys.readouterr()
    assert main(["--experiment", "smoke", "--out", str(out), "--resume", "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "another sweep" in err[0] and str(first.pid) in err[0]
    _finish(first)
    assert (out / "results.json").exists() and not (out / ".sweep.lock").exists()


@pytest.mark.slow
def test_a_dead_sweeps_lock_is_taken_over(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    out = tmp_path / "stale"
    out.mkdir()
    (out / ".sweep.lock").write_text(str(dead.pid))
    res = run_sweep(TINY, out, "tiny", progress=False, log=lambda *_: None)  # the interrupted sweeps' programs
    assert res["runs"] and not (out / ".sweep.lock").exists()


def test_incomplete_distributed_flags_are_refused(tmp_path, capsys):
    assert main(["--experiment", "smoke", "--out", str(tmp_path / "x"), "--coordinator", "127.0.0.1:1234"]) == 2
    assert "--num-processes" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


@pytest.mark.slow
def test_resume_after_sigkill_gives_identical_results(tmp_path):
    cfg_file = tmp_path / "exp.yaml"
    cfg_file.write_text(
        "experiments:\n  kill: " + json.dumps(TOY | {"n_runs": 3, "n_epochs": 4, "runs_per_step": 2}) + "\n"
    )  # two groups: runs 0-1, then run 2 (and a copy)
    cmd = [sys.executable, "-m", "mjx_space.sweep", "--experiment", "kill", "--config", str(cfg_file), "--no-progress"]
    ref = subprocess.run(cmd + ["--out", str(tmp_path / "ref")], capture_output=True, text=True)
    assert ref.returncode == 0, ref.stderr
    out = tmp_path / "killed"
    proc = subprocess.Popen(cmd + ["--out", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    runs_file = out / "checkpoints" / "runs.json"
    deadline = time.time() + 300
    while time.time() < deadline and not runs_file.exists() and proc.poll() is None:
        time.sleep(0.01)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    # killed after the first group's checkpoint and its finished runs, before the second group's
    assert not (out / "results.json").exists()
    assert sorted({r["run"] for r in json.loads(runs_file.read_text())}) == [0, 1]
    resumed = subprocess.run(cmd + ["--out", str(out), "--resume"], capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    a = json.loads((tmp_path / "ref" / "results.json").read_text())
    b = json.loads((out / "results.json").read_text())
    assert numbers(a) == numbers(b)
    assert a["median_runs"] == b["median_runs"]
    with np.load(tmp_path / "ref" / "embedding_median.npz") as x, np.load(out / "embedding_median.npz") as y:
        assert x.files == y.files and all(np.array_equal(x[k], y[k]) for k in x.files)


@pytest.mark.slow
def test_diverging_loss_stops_with_run_and_mode(tmp_path):
    cfg = make_config({**SMOKE.to_dict(), "lr": 1e30, "n_epochs": 3})
    with pytest.raises(Diverged, match=r"run \d+, mode (nominal|static|dynamic)"):
        run_sweep(cfg, tmp_path / "nan", "nan", progress=False, log=lambda *_: None)
    assert (tmp_path / "nan" / "checkpoints").exists()
    assert not (tmp_path / "nan" / "results.json").exists()


def test_unfinished_sweep_is_not_overwritten_without_resume(tmp_path, capsys):
    out = tmp_path / "o"
    (out / "checkpoints").mkdir(parents=True)
    (out / "checkpoints" / "meta.json").write_text("{}")
    assert main(["--experiment", "smoke", "--out", str(out), "--no-progress"]) == 2
    assert "--resume" in capsys.readouterr().err
    assert (out / "checkpoints" / "meta.json").exists()


TINY = make_config(TOY | {"n_epochs": 4})


@pytest.fixture(scope="module")
def tiny_ref(tmp_path_factory):
    """An uninterrupted sweep of TINY, the numbers every interrupted one must give."""
    return run_sweep(TINY, tmp_path_factory.mktemp("tiny_ref"), "tiny", progress=False, log=lambda *_: None)


def _stopped_after_epoch(tmp_path, monkeypatch, stop: int) -> Path:
    """A sweep of TINY interrupted right after its checkpoint at epoch `stop` (Orbax keeps the last two)."""
    out = tmp_path / "stopped"
    save = Checkpoints.save

    def save_then_stop(self, group, epoch, state):
        save(self, group, epoch, state)
        if epoch == stop:
            raise KeyboardInterrupt

    monkeypatch.setattr(Checkpoints, "save", save_then_stop)
    with pytest.raises(KeyboardInterrupt):
        run_sweep(TINY, out, "tiny", progress=False, log=lambda *_: None)
    monkeypatch.undo()
    assert sorted(int(d.name) for d in (out / "checkpoints" / "state" / "group_0").iterdir() if d.name.isdigit()) == [
        stop - 1,
        stop,
    ]
    return out


def _damage(step_dir: Path) -> None:
    """Truncate every file of a checkpoint to half its size (as a crash of the disk or the copy would)."""
    for f in step_dir.rglob("*"):
        if f.is_file():
            f.write_bytes(f.read_bytes()[: f.stat().st_size // 2])


@pytest.mark.slow
def test_resume_falls_back_past_a_damaged_checkpoint(tmp_path, monkeypatch, tiny_ref):
    ref = tiny_ref
    out = _stopped_after_epoch(tmp_path, monkeypatch, stop=3)
    _damage(out / "checkpoints" / "state" / "group_0" / "3")
    lines = []
    resumed = run_sweep(TINY, out, "tiny", resume=True, progress=False, log=lines.append)
    said = [line for line in lines if line.startswith("resume:")]
    assert len(said) == 1 and "epoch 3 is unreadable" in said[0] and "trying epoch 2" in said[0]
    assert numbers(resumed) == numbers(ref)
    kept = out / "checkpoints" / "damaged" / "group_0_epoch_3"
    assert str(kept) in said[0] and kept.is_dir() and any(kept.rglob("*"))  # moved aside, not deleted


@pytest.mark.slow
def test_resume_with_no_readable_checkpoint_is_one_line_and_exit_2(tmp_path, monkeypatch, capsys):
    out = _stopped_after_epoch(tmp_path, monkeypatch, stop=3)
    for step in ("2", "3"):
        _damage(out / "checkpoints" / "state" / "group_0" / step)
    cfg_file = tmp_path / "exp.yaml"
    cfg_file.write_text("experiments:\n  tiny: " + json.dumps(TINY.to_dict()) + "\n")
    capsys.readouterr()
    assert (
        main(["--experiment", "tiny", "--config", str(cfg_file), "--out", str(out), "--resume", "--no-progress"]) == 2
    )
    err = [line for line in capsys.readouterr().err.splitlines() if not line.startswith("resume:")]
    assert len(err) == 1 and err[0].startswith("error: ") and "no readable checkpoint" in err[0]


def test_checkpoints_from_before_a_key_existed_resume_at_its_default(tmp_path):
    from mjx_space.config import ConfigError

    root = tmp_path / "checkpoints"
    identity = {"experiment": "smoke", "config": SMOKE.to_dict(), "seed": 0}
    older = {**identity, "config": {k: v for k, v in SMOKE.to_dict().items() if k != "noise_sensor"}}
    root.mkdir()
    (root / "meta.json").write_text(json.dumps(older))
    Ledger(root, identity).check_identity()
    (root / "meta.json").write_text(json.dumps({**older, "config": {**older["config"], "dim_h": 4}}))
    with pytest.raises(ConfigError, match="another sweep"):
        Ledger(root, identity).check_identity()


@pytest.mark.slow
def test_a_checkpoint_of_another_structure_is_an_error_and_nothing_is_deleted(tmp_path, monkeypatch):
    """State written by other code (a leaf more): CheckpointMismatch naming the leaf; the checkpoints stay where they
    were."""
    from mjx_space.checkpoints import CheckpointMismatch

    out = _stopped_after_epoch(tmp_path, monkeypatch, stop=2)
    before = sorted(p.relative_to(out) for p in (out / "checkpoints").rglob("*"))
    restore = Checkpoints.restore_newest
    monkeypatch.setattr(
        Checkpoints,
        "restore_newest",
        lambda self, g, like, log: restore(self, g, {**like, "extra": np.zeros(3, np.float32)}, log),
    )
    with pytest.raises(CheckpointMismatch, match="extra missing"):
        run_sweep(TINY, out, "tiny", resume=True, progress=False, log=lambda *_: None)
    assert sorted(p.relative_to(out) for p in (out / "checkpoints").rglob("*")) == before


@pytest.mark.slow
def test_checkpoints_of_the_earlier_layout_are_adopted(tmp_path, monkeypatch, tiny_ref):
    """An earlier version's steps (group * 1,000,000 + epoch in one folder) resume as group_G/epoch, to the same
    numbers."""
    ref = tiny_ref
    out = _stopped_after_epoch(tmp_path, monkeypatch, stop=2)
    state = out / "checkpoints" / "state"
    for d in list((state / "group_0").iterdir()):
        if d.name.isdigit():
            d.rename(state / str(int(d.name)))
    (state / "group_0").rename(tmp_path / "rest")
    resumed = run_sweep(TINY, out, "tiny", resume=True, progress=False, log=lambda *_: None)
    assert numbers(resumed) == numbers(ref)


def test_the_flat_figures_scale_is_the_largest_distance_taken_in_blocks():
    """plots.diameter against scipy's pdist: 3,000 points in blocks of 256, and repeated rows (a pooled h's grid)."""
    from scipy.spatial.distance import pdist

    from mjx_space import plots

    x = np.random.default_rng(0).normal(size=(3000, 3))
    assert plots.diameter(x, rows=256) == pytest.approx(pdist(x).max(), rel=1e-12)
    assert plots.diameter(np.tile(x[:7], (5, 1))) == pytest.approx(pdist(x[:7]).max(), rel=1e-12)
