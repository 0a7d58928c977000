"""Faults made with the operating system: a full disk (a size-limited tmpfs), a folder made read-only (a remount) or
removed, too little memory (RLIMIT_AS).

Each sweep is the command line's `main`, its stderr captured at the file-descriptor level (so that
Orbax's threads' output counts too), and a second thread makes the fault at the moment it
watches for: one line, the exit code, the checkpoints written before it whole, and `--resume`
giving the numbers of an uninterrupted sweep once the fault is gone. The memory limit is set in a
subprocess, which is refused before it trains.
Mounting needs root (CI runs as root): elsewhere these tests are skipped, saying why, except
under CI, where they must run.
"""

import json
import os
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from toys import TOY

pytestmark = pytest.mark.slow

TINY = TOY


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


ARGS = ["--experiment", "tiny", "--no-progress"]
SIZES = ["--set", "n_transitions=10000", "n_rooms=10"]


def sweep(experiments: Path, out: Path, capfd, *extra: str, fault=None) -> tuple[int, str]:
    """`python -m mjx_space.sweep` on the tiny experiment, in this process: (exit code, stderr); fault runs beside it in
    a thread."""
    from mjx_space.sweep import main

    worker = threading.Thread(target=fault, daemon=True) if fault else None
    capfd.readouterr()
    if worker:
        worker.start()
    rc = main([*ARGS, "--config", str(experiments), "--out", str(out), *extra])
    if worker:
        worker.join(timeout=60)
    return rc, capfd.readouterr().err


def when(path_test, action, timeout: float = 300):
    """A fault: wait until path_test() holds, then act (polling every millisecond)."""

    def run():
        deadline = time.time() + timeout
        while time.time() < deadline and not path_test():
            time.sleep(0.001)
        action()

    return run


def remove(folder: Path) -> None:
    """Take folder away at once, as `mv` then `rm -r` do: a rename (atomic), then delete what was moved.

    `shutil.rmtree(folder)` alone races with Orbax's writer thread, which can make a new entry in a
    folder between rmtree's listing and its rmdir ("Directory not empty"), leaving folder in place.
    """
    gone = folder.with_name(folder.name + ".removed")
    os.rename(folder, gone)
    for _ in range(100):
        shutil.rmtree(gone, ignore_errors=True)
        if not gone.exists():
            return
        time.sleep(0.05)


def fill(disk: Path) -> None:
    """Take every free byte of disk, at once (posix_fallocate), then whatever is left, a block at a time."""
    with open(disk / "filler", "wb", buffering=0) as f:
        try:
            os.posix_fallocate(f.fileno(), 0, shutil.disk_usage(disk).free)
        except OSError:
            pass
        try:
            while True:
                f.write(b"\0" * 4096)
        except OSError:
            pass


def numbers(folder: Path):
    res = json.loads((folder / "results.json").read_text())
    return [(r["run"], r["mode"], r["D0"], r["D10"], r["losses"]) for r in res["runs"]]


@pytest.fixture(scope="module")
def reference(experiments, tmp_path_factory) -> tuple[Path, int]:
    """An uninterrupted sweep of the tiny experiment, and the size of one of its checkpoints on disk."""
    from mjx_space.sweep import main

    out = tmp_path_factory.mktemp("reference") / "out"
    assert main([*ARGS, "--config", str(experiments), "--out", str(out)]) == 0
    last = out / "checkpoints" / "state" / "group_0" / str(TINY["n_epochs"])
    return out, sum(f.stat().st_size for f in last.rglob("*") if f.is_file())


def steps(out: Path) -> list[str]:
    return sorted(d.name for d in (out / "checkpoints" / "state" / "group_0").iterdir())


LOG = ("results: ", "figures: ", "resume: ")  # the sweep's own lines about what it wrote or resumed, before a fault


def one_line(err: str, *words: str) -> str:
    """The one error line of stderr (after any of the sweep's own LOG lines, nothing else), holding words."""
    lines = [line for line in err.strip().splitlines() if not line.startswith(LOG)]
    assert len(lines) == 1 and lines[0].startswith("error: "), (
        f"{len(lines)} lines on stderr besides the log:\n{err[:3000]}"
    )
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]


def test_a_full_disk_is_found_before_a_checkpoint_is_written_and_resume_gives_the_same_numbers(
    tmpfs, experiments, reference, capfd
):
    ref, size = reference
    disk = tmpfs(int(1.6 * size))  # room for the first checkpoint, not for the second
    out = disk / "out"
    rc, err = sweep(experiments, out, capfd)
    assert rc == 4
    one_line(err, str(out), "the disk is full", "No space left on device", "--resume")
    assert steps(out) == ["1"] and (out / "checkpoints" / "state" / "group_0" / "1" / "commit_success.txt").exists()
    assert not list(out.rglob(".*.tmp*"))
    _mount(disk, "-o", f"remount,size={8 * size}")
    rc, err = sweep(experiments, out, capfd, "--resume")
    assert rc == 0, err
    assert numbers(out) == numbers(ref)


def test_a_disk_full_inside_orbaxs_save_is_one_line_and_leaves_the_unfinished_checkpoint_as_orbaxs_temporary(
    tmpfs, experiments, reference, capfd, monkeypatch
):
    """The save itself meets the full disk (our check before it is turned off: the fault is still the kernel's)."""
    import mjx_space.checkpoints

    _, size = reference
    disk = tmpfs(int(1.6 * size))
    out = disk / "out"
    monkeypatch.setattr(mjx_space.checkpoints, "SAVE_MARGIN", 0)
    rc, err = sweep(experiments, out, capfd)
    assert rc == 4
    one_line(err, "the disk is full", "No space left on device", "--resume")
    assert steps(out) == ["1", "2.orbax-checkpoint-tmp"]  # a resume takes 1 and replaces the unfinished one (as below)


def test_a_disk_that_fills_at_the_end_of_a_sweep_is_one_line_and_resume_gives_the_same_numbers(
    tmpfs, experiments, reference, capfd
):
    """Another program fills the disk as the last checkpoint is written: that save, or the files after it, fail."""
    ref, size = reference
    disk = tmpfs(8 * size)
    out = disk / "out"
    group = out / "checkpoints" / "state" / "group_0"
    last = str(TINY["n_epochs"])
    started = lambda: group.exists() and any(d.name.startswith(last) for d in group.iterdir())
    rc, err = sweep(experiments, out, capfd, fault=when(started, lambda: fill(disk)))
    assert rc == 4, err
    one_line(err, "the disk is full", "--resume")
    assert not list(out.rglob(".*.tmp*"))  # results.json is there only if whole: the fault may come after it
    if (out / "results.json").exists():
        assert numbers(out) == numbers(ref)
    (disk / "filler").unlink()
    rc, err = sweep(experiments, out, capfd, "--resume")
    assert rc == 0, err
    assert numbers(out) == numbers(ref)


def test_a_folder_made_read_only_is_one_line_and_resume_gives_the_same_numbers(tmpfs, experiments, reference, capfd):
    ref, size = reference
    disk = tmpfs(8 * size)
    out = disk / "out"
    first = out / "checkpoints" / "state" / "group_0" / "1" / "commit_success.txt"
    rc, err = sweep(experiments, out, capfd, fault=when(first.exists, lambda: _mount(disk, "-o", "remount,ro")))
    assert rc == 4, err
    one_line(err, str(out), "Read-only file system", "make it writable", "--resume")
    _mount(disk, "-o", "remount,rw")
    rc, err = sweep(experiments, out, capfd, "--resume")
    assert rc == 0, err
    assert numbers(out) == numbers(ref)


def test_an_out_folder_removed_during_the_sweep_is_one_line(tmp_path, experiments, capfd):
    out = tmp_path / "out"
    first = out / "checkpoints" / "state" / "group_0" / "1" / "commit_success.txt"
    rc, err = sweep(experiments, out, capfd, fault=when(first.exists, lambda: remove(out)))
    assert rc == 4, err
    assert not out.exists()
    one_line(err, str(out), "vanished", "run the sweep again")


def test_a_full_disk_at_the_start_is_one_line_and_nothing_is_written(tmpfs, experiments, capfd):
    disk = tmpfs(1 << 20)
    fill(disk)
    out = disk / "out"
    rc, err = sweep(experiments, out, capfd)
    assert rc == 4
    one_line(err, str(out), "the disk is full", "No space left on device", "run the sweep again")
    assert not (out / "checkpoints").exists() and not (out / ".sweep.lock").exists()


def test_a_sweep_that_cannot_fit_in_memory_is_refused_before_it_starts(tmp_path, experiments):
    """Under a 3 GiB address-space limit (set in a subprocess) a sweep of the paper's data is refused in one line."""
    out = tmp_path / "out"
    code = (
        "import resource, sys\nresource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))\n"
        "from mjx_space.sweep import main\n"
        f"sys.exit(main({[*ARGS, '--config', str(experiments), '--out', str(out), *SIZES]!r}))"
    )
    t0 = time.time()
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 2, r.stderr
    line = one_line(r.stderr, "memory", "GB", "ulimit -v")
    assert "3.2 GB" in line  # the limit, in the same units as the estimate
    assert not out.exists() and time.time() - t0 < 60
