"""The sweep end to end on `smoke` settings: outputs, determinism, resume after SIGKILL, divergence."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from mjx_space.config import load_config, make_config
from mjx_space.sweep import Diverged, run_sweep

SMOKE = load_config("smoke")


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    out = tmp_path_factory.mktemp("smoke")
    return out, run_sweep(SMOKE, out, "smoke", seed=0, progress=False, log=lambda *_: None)


def numbers(results):
    return [(r["run"], r["mode"], r["D0"], r["D10"], r["losses"]) for r in results["runs"]]


def test_outputs(smoke):
    out, res = smoke
    for name in ("results.json", "results.csv", "dissimilarity.png", "embedding.png", "embedding_2d.png", "profiles.png", "spectra.png",
                 "distances.png"):
        assert (out / name).stat().st_size > 0
    on_disk = json.loads((out / "results.json").read_text())
    for key in ("experiment", "config", "seed", "versions", "timings_s", "runs", "summary", "tests", "devices"):
        assert key in on_disk
    assert {(r["run"], r["mode"]) for r in on_disk["runs"]} == {(i, m) for i in range(2) for m in SMOKE.modes}
    assert set(on_disk["summary"]) == set(SMOKE.modes)
    assert len((out / "results.csv").read_text().splitlines()) == 1 + 2 * 3
    assert not list(out.glob(".*tmp*"))


def test_smoke_gives_the_numbers_recorded_before(smoke):
    """A smoke sweep gives the numbers recorded in tests/data (catches a change of behaviour in a refactoring)."""
    _, res = smoke
    recorded = json.loads((Path(__file__).parent / "data" / "smoke_seed0.json").read_text())
    assert {k: SMOKE.to_dict().get(k) for k in recorded["config"]} == recorded["config"]
    got = {(r["run"], r["mode"]): r for r in res["runs"]}
    for want in recorded["runs"]:
        r = got[(want["run"], want["mode"])]
        for key in ("D0", "D10", "final_loss"):
            assert r[key] == pytest.approx(want[key], rel=1e-4), (want["run"], want["mode"], key)


def test_same_seed_same_numbers_other_seed_other(smoke, tmp_path):
    _, res = smoke
    again = run_sweep(SMOKE, tmp_path / "a", "smoke", seed=0, progress=False, log=lambda *_: None)
    assert numbers(again) == numbers(res)
    other = run_sweep(SMOKE, tmp_path / "b", "smoke", seed=1, progress=False, log=lambda *_: None)
    assert [r["D0"] for r in other["runs"]] != [r["D0"] for r in res["runs"]]


def test_results_do_not_depend_on_grouping(smoke, tmp_path):
    _, res = smoke
    one_at_a_time = make_config({**SMOKE.to_dict(), "runs_per_step": 1})
    alone = run_sweep(one_at_a_time, tmp_path / "c", "smoke", seed=0, progress=False, log=lambda *_: None)
    for a, b in zip(numbers(alone), numbers(res)):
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


def test_two_devices_and_two_processes_give_the_numbers_of_one_device(tmp_path):
    """The runs axis sharded over 2 XLA devices, or over 2 processes joined by jax.distributed, changes nothing."""
    one = _smoke_in_subprocess(tmp_path / "one", {"MJX_SPACE_CPU_DEVICES": "1"})
    _finish(one)
    two = _smoke_in_subprocess(tmp_path / "two", {"XLA_FLAGS": "--xla_force_host_platform_device_count=2"})
    _finish(two)
    port = _free_port()
    procs = [_smoke_in_subprocess(tmp_path / "procs", {"MJX_SPACE_CPU_DEVICES": "1"},
                                  ("--coordinator", f"127.0.0.1:{port}", "--num-processes", "2", "--process-id", str(i)))
             for i in range(2)]
    for p in procs:
        _finish(p)
    ref = json.loads((tmp_path / "one" / "results.json").read_text())
    assert ref["devices"] == 1
    for name, devices in (("two", 2), ("procs", 2)):
        res = json.loads((tmp_path / name / "results.json").read_text())
        assert res["devices"] == devices
        assert res["processes"] == (2 if name == "procs" else 1)
        for a, b in zip(numbers(ref), numbers(res), strict=True):
            assert a[:2] == b[:2]
            assert a[2] == pytest.approx(b[2], rel=1e-4) and a[3] == pytest.approx(b[3], rel=1e-4)
            assert a[4] == pytest.approx(b[4], rel=1e-4)


def test_incomplete_distributed_flags_are_refused(tmp_path, capsys):
    from mjx_space.sweep import main

    assert main(["--experiment", "smoke", "--out", str(tmp_path / "x"), "--coordinator", "127.0.0.1:1234"]) == 2
    assert "--num-processes" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_resume_after_sigkill_gives_identical_results(tmp_path):
    cfg_file = tmp_path / "exp.yaml"
    cfg_file.write_text(
        "experiments:\n  kill:\n    n_runs: 3\n    n_rooms: 1\n    n_transitions: 256\n    n_epochs: 4\n"
        "    batch_size: 64\n    chunk_epochs: 1\n    grid_n: 3\n    n_alphas: 3\n    runs_per_step: 1\n"
    )
    cmd = [sys.executable, "-m", "mjx_space.sweep", "--experiment", "kill", "--config", str(cfg_file), "--no-progress"]
    ref = subprocess.run(cmd + ["--out", str(tmp_path / "ref")], capture_output=True, text=True)
    assert ref.returncode == 0, ref.stderr
    out = tmp_path / "killed"
    proc = subprocess.Popen(cmd + ["--out", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    runs_file = out / "checkpoints" / "runs.json"
    deadline = time.time() + 300
    while time.time() < deadline and not (runs_file.exists() and (out / "checkpoints" / "state").exists()
                                          and any((out / "checkpoints" / "state").iterdir())):
        time.sleep(0.05)
    time.sleep(0.3)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not (out / "results.json").exists()
    resumed = subprocess.run(cmd + ["--out", str(out), "--resume"], capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    a = json.loads((tmp_path / "ref" / "results.json").read_text())
    b = json.loads((out / "results.json").read_text())
    assert numbers(a) == numbers(b)


def test_diverging_loss_stops_with_run_and_mode(tmp_path):
    cfg = make_config({**SMOKE.to_dict(), "lr": 1e30, "n_epochs": 3})
    with pytest.raises(Diverged, match=r"run \d+, mode (nominal|static|dynamic)"):
        run_sweep(cfg, tmp_path / "nan", "nan", progress=False, log=lambda *_: None)
    assert (tmp_path / "nan" / "checkpoints").exists()
    assert not (tmp_path / "nan" / "results.json").exists()


def test_unfinished_sweep_is_not_overwritten_without_resume(tmp_path, capsys):
    from mjx_space.sweep import main

    out = tmp_path / "o"
    (out / "checkpoints").mkdir(parents=True)
    (out / "checkpoints" / "meta.json").write_text("{}")
    assert main(["--experiment", "smoke", "--out", str(out), "--no-progress"]) == 2
    assert "--resume" in capsys.readouterr().err
    assert (out / "checkpoints" / "meta.json").exists()
