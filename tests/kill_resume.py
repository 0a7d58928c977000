"""Kill a small sweep at random moments, resume it, and check every result against an uninterrupted sweep, bit for bit.

    python tests/kill_resume.py [--kills 10] [--seed 0] [--out docs/kill_resume]

A sweep of 3 runs in two groups (6 epochs in chunks of one, so a save follows every epoch) is run
once uninterrupted; then, --kills times, started afresh and killed with SIGKILL at a random moment
of its progress: once the groups' saved epochs add up to a number drawn from 1 to 12, after a
further random 0 to 1 s (so the kill falls in training, in a save, in a group's metric or in the
writing of results, whatever the machine's speed). Each is resumed with --resume until it finishes,
and its results.json compared with the uninterrupted one (every run's D0, D10, loss curve and
profile). Writes OUT/kills.md.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

EXPERIMENT = (
    "experiments:\n  kill:\n    n_runs: 3\n    n_rooms: 1\n    n_transitions: 256\n    n_epochs: 6\n"
    "    batch_size: 64\n    chunk_epochs: 1\n    grid_n: 3\n    n_alphas: 3\n    runs_per_step: 2\n"
)


def numbers(path: Path) -> list:
    res = json.loads(path.read_text())
    return [(r["run"], r["mode"], r["D0"], r["D10"], r["losses"], r["profile"]) for r in res["runs"]]


def state(out: Path) -> str:
    """What the killed sweep had left on disk: finished runs and checkpoints per group."""
    ckpt = out / "checkpoints"
    if not (ckpt / "meta.json").exists():
        return "nothing yet"
    runs = json.loads((ckpt / "runs.json").read_text()) if (ckpt / "runs.json").exists() else []
    saved = {
        d.name: sorted(int(e.name) for e in d.iterdir() if e.name.isdigit())
        for d in sorted((ckpt / "state").glob("group_*"))
    }
    return f"runs finished {sorted({r['run'] for r in runs})}, checkpoints (epochs) {saved or 'none'}"


def progress(out: Path) -> int:
    """Epochs saved so far, over the groups (the newest checkpoint of each)."""
    saved = out / "checkpoints" / "state"
    if not saved.is_dir():
        return 0
    return sum(max((int(e.name) for e in g.iterdir() if e.name.isdigit()), default=0) for g in saved.glob("group_*"))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kills", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("docs/kill_resume"))
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    work = Path(tempfile.mkdtemp(prefix="kill_resume_"))
    (work / "exp.yaml").write_text(EXPERIMENT)
    env = {**os.environ, "JAX_COMPILATION_CACHE_DIR": str(work / "jax_cache")}
    cmd = [
        sys.executable,
        "-m",
        "mjx_space.sweep",
        "--experiment",
        "kill",
        "--config",
        str(work / "exp.yaml"),
        "--no-progress",
    ]
    subprocess.run(
        cmd + ["--out", str(work / "warm")], env=env, capture_output=True, check=True
    )  # fills the compile cache
    t0 = time.perf_counter()
    subprocess.run(cmd + ["--out", str(work / "ref")], env=env, capture_output=True, check=True)
    wall = time.perf_counter() - t0
    ref = numbers(work / "ref" / "results.json")
    rows = []
    for k in range(args.kills):
        out = work / f"killed{k}"
        target, delay = int(rng.integers(1, 13)), float(rng.uniform(0.0, 1.0))
        proc = subprocess.Popen(
            cmd + ["--out", str(out)], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
        )
        while progress(out) < target and proc.poll() is None:
            time.sleep(0.01)
        time.sleep(delay)
        finished_first = proc.poll() is not None
        if not finished_first:
            os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        at = f"{target} epochs saved + {delay:.2f} s"
        left = "finished before the kill" if finished_first else state(out)
        resumes = 0
        while not (out / "results.json").exists():
            resume = ["--resume"] if (out / "checkpoints" / "meta.json").exists() else []
            done = subprocess.run(cmd + ["--out", str(out)] + resume, env=env, capture_output=True, text=True)
            resumes += 1
            if done.returncode != 0 or resumes > 3:
                rows.append((k, at, left, resumes, f"resume failed: {done.stderr.strip().splitlines()[-1:]}"))
                break
        else:
            rows.append((k, at, left, resumes, "identical" if numbers(out / "results.json") == ref else "**differs**"))
        print(rows[-1], flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    lines = [
        (
            f"Uninterrupted sweep: {wall:.1f} s (compiled programs cached). `python tests/kill_resume.py "
            f"--kills {args.kills} --seed {args.seed}`."
        ),
        "",
        "| kill | killed at | left on disk at the kill | resumes | results against the uninterrupted sweep |",
        "|---|---|---|---|---|",
    ]
    lines += [f"| {k} | {at} | {left} | {n} | {verdict} |" for k, at, left, n, verdict in rows]
    (args.out / "kills.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    shutil.rmtree(work, ignore_errors=True)
    return 0 if all(r[-1] == "identical" for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
