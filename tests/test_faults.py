"""Faults made with the operating system: a full disk (a size-limited tmpfs), a folder made read-only (a remount) or removed, too little memory (RLIMIT_AS).

Each sweep runs in a subprocess, as a user's would, so that what it prints to stderr (its own lines
and Orbax's threads') is what is checked: one line, the exit code, the checkpoints written before
it whole, and `--resume` giving the numbers of an uninterrupted sweep once the fault is gone.
Mounting needs root (CI runs as root): elsewhere these tests are skipped, saying why, except
under CI, where they must run.
"""

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

TINY = {"n_runs": 2, "n_rooms": 1, "n_transitions": 256, "n_epochs": 2, "batch_size": 64, "chunk_epochs": 1,
        "grid_n": 3, "n_alphas": 3}


def _cannot(reason: str) -> None:
    if os.environ.get("CI"):
        pytest.fail(f"{reason}: CI must make this fault for real")
    pytest.skip(reason)


def _mount(folder: Path, *options: str) -> None:
    result = subprocess.run(["mount", *options, folder], capture_output=True, text=True)
    if result.returncode:
        _cannot(f"mount {' '.join(options)} refused: {result.stderr.strip()}")


@pytest.fixture
def tmpfs(tmp_path):
    """mount(size_bytes) mounts a tmpfs of that size at tmp_path/disk and returns the folder; unmounted afterwards."""
    if os.geteuid() != 0 or shutil.which("mount") is None:
        _cannot("mounting a tmpfs needs root and mount(8)")
    folder = tmp_path / "disk"
    folder.mkdir()
    mounted = []

    def mount(size: int) -> Path:
        _mount(folder, "-t", "tmpfs", "-o", f"size={size}", "tmpfs")
        mounted.append(folder)
        return folder

    yield mount
    for f in mounted:
        subprocess.run(["umount", "-l", f], capture_output=True)


@pytest.fixture(scope="module")
def experiments(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("faults") / "exp.yaml"
    path.write_text("experiments:\n  tiny: " + json.dumps(TINY) + "\n")
    return path


def sweep(experiments: Path, out: Path, *extra: str, prelude: str = "", wait: bool = True, rlimit_as: int | None = None):
    """`python -m mjx_space.sweep` on the tiny experiment (prelude: Python run first in the same process)."""
    code = (f"import sys\n{prelude}\nfrom mjx_space.sweep import main\n"
            f"sys.exit(main({['--experiment', 'tiny', '--config', str(experiments), '--out', str(out), '--no-progress', *extra]!r}))")
    if rlimit_as is not None:
        code = f"import resource\nresource.setrlimit(resource.RLIMIT_AS, ({rlimit_as}, {rlimit_as}))\n" + code
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if not wait:
        return proc
    stdout, stderr = proc.communicate(timeout=600)
    return proc.returncode, stdout, stderr


def numbers(folder: Path):
    res = json.loads((folder / "results.json").read_text())
    return [(r["run"], r["mode"], r["D0"], r["D10"], r["losses"]) for r in res["runs"]]


@pytest.fixture(scope="module")
def reference(experiments, tmp_path_factory) -> tuple[Path, int]:
    """An uninterrupted sweep of the tiny experiment, and the size of one of its checkpoints on disk."""
    out = tmp_path_factory.mktemp("reference") / "out"
    rc, _, err = sweep(experiments, out)
    assert rc == 0, err
    last = out / "checkpoints" / "state" / "group_0" / str(TINY["n_epochs"])
    return out, sum(f.stat().st_size for f in last.rglob("*") if f.is_file())


def steps(out: Path) -> list[str]:
    return sorted(d.name for d in (out / "checkpoints" / "state" / "group_0").iterdir())


def one_line(err: str, *words: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, f"{len(lines)} lines on stderr:\n{err[:3000]}"
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]


def test_a_full_disk_is_found_before_a_checkpoint_is_written_and_resume_gives_the_same_numbers(tmpfs, experiments, reference):
    ref, size = reference
    disk = tmpfs(int(1.6 * size))  # room for the first checkpoint, not for the second
    out = disk / "out"
    rc, _, err = sweep(experiments, out)
    assert rc == 4
    one_line(err, str(out), "the disk is full", "No space left on device", "--resume")
    assert steps(out) == ["1"] and (out / "checkpoints" / "state" / "group_0" / "1" / "commit_success.txt").exists()
    assert not list(out.rglob(".*.tmp*"))
    _mount(disk, "-o", f"remount,size={8 * size}")
    rc, _, err = sweep(experiments, out, "--resume")
    assert rc == 0, err
    assert numbers(out) == numbers(ref)


def test_a_disk_full_inside_orbaxs_save_is_one_line_and_the_unfinished_checkpoint_is_set_aside(tmpfs, experiments, reference):
    """The save itself meets the full disk (our check before it is turned off in that process: the fault is the kernel's)."""
    ref, size = reference
    disk = tmpfs(int(1.6 * size))
    out = disk / "out"
    rc, _, err = sweep(experiments, out, prelude="import mjx_space.checkpoints as c; c.SAVE_MARGIN = 0")
    assert rc == 4
    one_line(err, "the disk is full", "No space left on device", "--resume")
    assert steps(out) == ["1", "2.orbax-checkpoint-tmp"]  # a resume takes 1 and replaces the unfinished one (as below)


def test_a_disk_that_fills_at_the_end_of_a_sweep_is_one_line_and_resume_gives_the_same_numbers(tmpfs, experiments, reference):
    """Another program fills the disk as the last checkpoint is written: that save, or the run files and results after it, fail."""
    ref, size = reference
    disk = tmpfs(8 * size)
    out = disk / "out"
    proc = sweep(experiments, out, wait=False)
    last = out / "checkpoints" / "state" / "group_0"
    deadline = time.time() + 300
    while time.time() < deadline and proc.poll() is None and not any(
            d.name.startswith(str(TINY["n_epochs"])) for d in (last.iterdir() if last.exists() else ())):
        time.sleep(0.001)
    filler = disk / "filler"
    with open(filler, "wb", buffering=0) as f:
        try:
            while True:
                f.write(b"\0" * (1 << 20))
        except OSError:
            pass
    _, err = proc.communicate(timeout=600)
    assert proc.returncode == 4, err
    one_line(err, "the disk is full", "--resume")
    assert not (out / "results.json").exists() and not list(out.rglob(".*.tmp*"))
    filler.unlink()
    rc, _, err = sweep(experiments, out, "--resume")
    assert rc == 0, err
    assert numbers(out) == numbers(ref)


def test_a_folder_made_read_only_is_one_line_and_resume_gives_the_same_numbers(tmpfs, experiments, reference):
    ref, size = reference
    disk = tmpfs(8 * size)
    out = disk / "out"
    proc = sweep(experiments, out, wait=False)
    first = out / "checkpoints" / "state" / "group_0" / "1" / "commit_success.txt"
    deadline = time.time() + 300
    while time.time() < deadline and proc.poll() is None and not first.exists():
        time.sleep(0.005)
    _mount(disk, "-o", "remount,ro")
    _, err = proc.communicate(timeout=600)
    assert proc.returncode == 4, err
    one_line(err, str(out), "Read-only file system", "make it writable", "--resume")
    _mount(disk, "-o", "remount,rw")
    rc, _, err = sweep(experiments, out, "--resume")
    assert rc == 0, err
    assert numbers(out) == numbers(ref)


def test_an_out_folder_removed_during_the_sweep_is_one_line(tmp_path, experiments):
    out = tmp_path / "out"
    proc = sweep(experiments, out, wait=False)
    first = out / "checkpoints" / "state" / "group_0" / "1" / "commit_success.txt"
    deadline = time.time() + 300
    while time.time() < deadline and proc.poll() is None and not first.exists():
        time.sleep(0.005)
    shutil.rmtree(out)
    _, err = proc.communicate(timeout=600)
    assert proc.returncode == 4, err
    one_line(err, str(out), "vanished", "run the sweep again")


def test_a_sweep_that_cannot_fit_in_memory_is_refused_before_it_starts(tmp_path, experiments):
    """Under a 3 GiB address-space limit a sweep of the paper's data is refused in one line, naming its estimate and the limit."""
    out = tmp_path / "out"
    t0 = time.time()
    rc, _, err = sweep(experiments, out, "--set", "n_transitions=10000", "n_rooms=10", rlimit_as=3 << 30)
    assert rc == 2
    line = one_line(err, "memory", "GB")
    assert "3.2 GB" in line  # the limit, in the same units as the estimate
    assert not out.exists() and time.time() - t0 < 60


def test_a_full_disk_at_the_start_is_one_line_and_nothing_is_written(tmpfs, experiments):
    disk = tmpfs(1 << 20)
    with open(disk / "filler", "wb", buffering=0) as f:
        try:
            while True:
                f.write(b"\0" * 4096)
        except OSError:
            pass
    out = disk / "out"
    rc, _, err = sweep(experiments, out)
    assert rc == 4
    one_line(err, str(out), "the disk is full", "No space left on device", "run the sweep again")
    assert not (out / "checkpoints").exists() and not (out / ".sweep.lock").exists()
