"""The host loop over compiled chunks of training, with checkpoints: `run_sweep(cfg, out, ...)`.

Runs are trained in groups (one run per device by default, sharded over `jax.devices()` of every
process, several hosts joining through `--coordinator`; the modes of a run are vmapped). Between
chunks of epochs the host draws progress and saves an Orbax checkpoint; a finished group's results
go to checkpoints/runs.json. Everything is a pure function of the seed, so `--resume` regenerates
the group's data and continues from the checkpoint to the same numbers as an uninterrupted sweep.
The command line (`python -m mjx_space.sweep`) is `mjx_space.sweep`; scripts and notebooks call
`run_sweep` here.
"""

from __future__ import annotations

import errno
import hashlib
import os
import shutil
import sys
import time
from collections.abc import Callable
from pathlib import Path

import jax
import numpy as np
from tqdm.auto import tqdm

from mjx_space import devices, lifetime, memory, plots, precheck
from mjx_space.body import Body, check_body, mjcf_path
from mjx_space.checkpoints import Checkpoints
from mjx_space.config import Config, ConfigError
from mjx_space.explore import HOP, motor_grid
from mjx_space.ledger import Ledger
from mjx_space.plugins import records as plugin_records
from mjx_space.results import (
    EMBEDDING,
    HELDOUT,
    MEDIAN,
    atomic_write,
    embedding_arrays,
    load_embedding,
    median_embedding,
    median_runs,
    non_finite,
    npz_bytes,
    run_records,
    summarise,
    versions,
    write_outputs,
)
from mjx_space.run import Program, groups, program
from mjx_space.stats import claim_tests
from mjx_space.train import alphas_profile


class Diverged(RuntimeError):
    """A training loss became NaN or infinite."""


LOCK = ".sweep.lock"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def acquire_lock(out: Path, name: str = LOCK) -> Path | None:
    """Claim out for this sweep (a file holding our pid); ConfigError if a live process holds it. A dead holder's lock
    is taken over."""
    if not devices.is_main():
        return None
    path = out / name
    try:
        out.mkdir(parents=True, exist_ok=True)
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            try:
                holder = int(path.read_text().strip() or 0)
            except (OSError, ValueError):
                holder = 0
            if holder and holder != os.getpid() and _alive(holder):
                raise ConfigError(
                    f"--out {out}: another sweep (pid {holder}) is writing there; wait for it to finish "
                    "or use another --out"
                ) from None
            path.write_text(str(os.getpid()))
            return path
        try:
            with os.fdopen(fd, "w") as f:
                f.write(str(os.getpid()))
        except OSError:
            path.unlink(missing_ok=True)
            raise
    except OSError as e:
        if e.errno == errno.ENOSPC:
            raise  # a full disk is told as such (mjx_space.sweep: exit 4)
        raise ConfigError(f"--out {out}: cannot write there ({e.strerror or type(e).__name__})") from None
    return path


def release_lock(path: Path | None) -> None:
    """Give out back, if this process still holds it."""
    try:
        if path is not None and path.read_text().strip() == str(os.getpid()):
            path.unlink()
    except OSError:
        pass


def prepare_out(out: Path, resume: bool) -> None:
    """Check that out can hold this sweep (one-line ConfigError if not) and clear a finished sweep's state."""
    ckpt_dir = out / "checkpoints"
    try:
        if out.exists() and not out.is_dir():
            raise ConfigError(f"--out {out}: exists and is not a folder")
        if not resume and ckpt_dir.exists():
            if not (out / "results.json").exists():
                raise ConfigError(
                    f"{out} holds an unfinished sweep: add --resume to continue it, or delete {ckpt_dir} to start again"
                )
            if devices.is_main():
                shutil.rmtree(ckpt_dir)
        if devices.is_main():
            out.mkdir(parents=True, exist_ok=True)
            atomic_write(out / ".writable", b"")
            (out / ".writable").unlink()
            if not resume:
                (out / "results.json").unlink(missing_ok=True)
    except OSError as e:
        if e.errno == errno.ENOSPC:
            raise
        raise ConfigError(f"--out {out}: cannot write there ({e.strerror or type(e).__name__})") from None
    devices.sync("mjx_space.loop: folder ready")


def embedding_path(root: Path, run: int) -> Path:
    """Where a finished run's embedding waits in the checkpoints until the sweep chooses which runs the figures draw."""
    return root / "embeddings" / f"run_{run}.npz"


def final_embeddings(root: Path, chosen: dict[str, int]) -> dict[str, dict]:
    """Run 0's embedding and the median runs' ({} for a file whose runs' arrays are missing, as in checkpoints of older
    versions)."""
    per_run = {r: load_embedding(embedding_path(root, r)) for r in {0, *chosen.values()}}
    per_run[0] = per_run[0] or load_embedding(root / EMBEDDING)
    median = median_embedding(per_run, chosen) if chosen and all(per_run[r] for r in chosen.values()) else {}
    return {EMBEDDING: per_run[0], MEDIAN: median}


def train_group(
    prog: Program, ckpt: Checkpoints, g: int, runs: list[int], seed: int, bar, log
) -> tuple[dict, np.ndarray, dict]:
    """Data, training from the newest checkpoint (if any) and the metric of one group: (metrics, loss curves, timings).

    With a schedule each phase trains on its own world's data, Adam starts over where the phase says so, and h is
    evaluated at every chunk's end (`metrics["path"]`, `mjx_space.lifetime`)."""
    cfg = prog.cfg
    keys = prog.keys(runs, seed)
    parts = lifetime.segments(cfg)
    ends = lifetime.chunk_ends(cfg)
    fresh = {
        "state": prog.start(keys),
        "losses": np.full((prog.group, len(cfg.modes), cfg.n_epochs), np.nan, np.float32),
    }
    if cfg.schedule:
        fresh |= lifetime.empty_path(cfg, prog.group, len(motor_grid(cfg.grid_n, Body.of(cfg).n_motors)))
    epoch, saved = ckpt.restore_newest(g, fresh, log)
    bar.update(epoch)
    state, curve = saved["state"], np.asarray(saved["losses"]).copy()
    path = {k: np.asarray(saved[k]).copy() for k in ("path_D0", "path_D10", "path_h") if k in saved}
    t_data = t_train = 0.0
    data, held = None, None
    while epoch < cfg.n_epochs:
        k = next(i for i, s in enumerate(parts) if s.start <= epoch < s.end)
        part = parts[k]
        if held != k:
            data = None  # the last world's data go before the next's are made
            t0 = time.perf_counter()
            source = program(part.data, prog.group) if cfg.schedule else prog
            data = jax.block_until_ready(source.data(keys))
            t_data += time.perf_counter() - t0
            held = k
        train = program(part.optimiser, prog.group) if cfg.schedule else prog
        t0 = time.perf_counter()
        if part.restart and epoch == part.start:
            state = train.restart(state)
        end = min(e for e in ends if e > epoch)
        n = min(end, part.end) - epoch
        state, losses = train.chunk(n)((state, data))
        losses = devices.to_host(losses)
        bad = ~np.isfinite(losses)
        if bad.any():
            i, j, kk = map(int, np.argwhere(bad)[0])
            raise Diverged(
                f"training diverged: run {runs[i]}, mode {cfg.modes[j]}: loss is "
                f"{losses[i, j, kk]} at epoch {epoch + kk + 1}"
            )
        curve[..., epoch : epoch + n] = losses
        epoch += n
        if path:
            at = prog.evaluate_grid(state.params)
            idx = ends.index(epoch)
            path["path_D0"][idx], path["path_D10"][idx], path["path_h"][idx] = at["D0"], at["D10"], at["h"]
        ckpt.save(g, epoch, {"state": state, "losses": curve, **path})
        t_train += time.perf_counter() - t0
        bar.update(n)
        bar.set_postfix(loss=f"{losses[..., -1].mean():.4f}", runs=f"{runs[0]}-{runs[-1]}")
    t0 = time.perf_counter()
    metrics = prog.evaluate(state.params, keys)
    if path:
        metrics["path"] = path
    if cfg.n_heldout:
        source = program(parts[-1].data, prog.group) if cfg.schedule else prog
        held = source.heldout(keys)
        loss = devices.to_host(source.heldout_loss((state.params, held)))
        metrics["measures"] = dict(metrics.get("measures", {})) | {HELDOUT: loss}
    return metrics, curve, {"data": t_data, "train": t_train, "metric": time.perf_counter() - t0}


def chosen_components(cfg: Config) -> tuple[tuple[str, str], ...]:
    """Every (kind, name) component a config picks: its network, world, explorations and measures."""
    return (
        ("network", cfg.network),
        ("world", cfg.world),
        *(("exploration", m) for m in cfg.modes),
        *(("measure", m) for m in cfg.measures),
    )


def sources(cfg: Config) -> dict:
    """The sha256 of the sources a config reads beyond itself (its plugins, its body's MJCF file): a resume refuses a
    change."""

    out = {}
    if plugins := plugin_records(cfg.plugins, chosen_components(cfg)):
        out["plugins"] = {r["plugin"]: r["sha256"] for r in plugins}
    if cfg.body is not None:
        out["body"] = {cfg.body.mjcf: hashlib.sha256(mjcf_path(cfg.body.mjcf).read_bytes()).hexdigest()}
    return out


def _warn(line: str) -> None:
    print(f"warning: {line}", file=sys.stderr)


def check_sweep(cfg: Config, out: Path, sharing: int = 1, warn: Callable[[str], None] = _warn) -> dict[str, float]:
    """Everything that can refuse a sweep before it writes anything (ConfigError in one line): the devices' grouping,
    the memory, the chosen components on small inputs, the body's workspace, the output folder; returns the memory
    estimate. What is allowed but likely unmeant (a joint that moves nothing the camera sees) goes to `warn`, a line
    each."""
    try:
        group = devices.group_size(cfg.runs_per_step)
    except ValueError as e:
        raise ConfigError(str(e)) from None
    need = memory.check(cfg, group // jax.process_count(), sharing)
    precheck.check(cfg)
    body = Body.of(cfg)
    for name in check_body(body, motor_grid(cfg.grid_n, body.n_motors), HOP, cfg.hop_z):
        warn(
            f"body: joint '{name}' does not move the sensor '{body.mjcf.sensor}' (the camera's orientation is"
            " world-fixed): its motor moves nothing the agent sees, as a distractor's; leave it out of joints to"
            " drop it"
        )
    if out.exists() and not out.is_dir():
        raise ConfigError(f"--out {out}: exists and is not a folder")
    return need


def run_sweep(
    cfg: Config,
    out: Path,
    experiment: str = "custom",
    seed: int = 0,
    resume: bool = False,
    progress: bool = True,
    log: Callable[[str], None] = print,
    sharing: int = 1,
    only: tuple[int, ...] | None = None,
) -> dict:
    """Run (or resume) a sweep and write its results into out; returns results.json's content.

    sharing: how many sweeps run at once on this machine (a study's workers), for the memory check.
    only: train these groups of runs alone (a study's Dask task), each group's records in a file of its own and nothing
    else written: a later call without `only` (resume=True) finds every group finished and writes the results.

    out is locked while the sweep runs: a second sweep on the same folder is refused (ConfigError).
    precision "auto" becomes this machine's (`devices.precision_for`) before anything is recorded, so
    results.json and the checkpoints name the precision that ran.
    """
    out = Path(out)
    cfg = cfg.replace(precision=devices.precision_for(cfg.precision))
    check_sweep(cfg, out, sharing)
    lock = acquire_lock(out, LOCK if only is None else f"{LOCK}.group{'-'.join(map(str, only))}")
    try:
        return _run_sweep(cfg, out, experiment, seed, resume, progress, log, only)
    finally:
        release_lock(lock)


def _run_sweep(
    cfg: Config,
    out: Path,
    experiment: str,
    seed: int,
    resume: bool,
    progress: bool,
    log: Callable[[str], None],
    only: tuple[int, ...] | None = None,
) -> dict:

    t_start = time.perf_counter()
    out = Path(out)
    try:
        group = devices.group_size(cfg.runs_per_step)
    except ValueError as e:
        raise ConfigError(str(e)) from None
    prepare_out(out, resume)
    identity = {"experiment": experiment, "config": cfg.to_dict(), "seed": seed}
    if found := sources(cfg):
        identity["sources"] = found
    ledger = Ledger(out / "checkpoints", identity, devices.is_main())
    ledger.check_identity()
    ckpt = Checkpoints(out / "checkpoints")
    finished = ledger.finished() if resume else []
    done = {r["run"] for r in finished}
    timings = {"data": 0.0, "train": 0.0, "metric": 0.0}
    prog = program(cfg, group)
    plan = groups(cfg.n_runs, group)
    bar = tqdm(
        total=len(plan) * cfg.n_epochs,
        unit="epoch",
        desc=experiment,
        file=sys.stderr,
        dynamic_ncols=True,
        disable=not (progress and devices.is_main()),
    )
    try:
        for g, (runs, real) in enumerate(plan):
            if all(r in done for r in runs[:real]) or (only is not None and g not in only):
                bar.update(cfg.n_epochs)
                continue
            metrics, curve, spent = train_group(prog, ckpt, g, runs, seed, bar, log)
            for k, v in spent.items():
                timings[k] += v
            new = [i for i in range(real) if runs[i] not in done]
            fresh = [runs[i] for i in new]
            path = metrics.pop("path", None)
            records = run_records(fresh, cfg.modes, jax.tree.map(lambda v: v[new], metrics), curve[new])
            if path is not None:
                for rec in records:
                    i, j = runs.index(rec["run"]), cfg.modes.index(rec["mode"])
                    rec |= lifetime.measures(cfg, path, i, j)
            finished += records
            done.update(fresh)
            if devices.is_main():
                embedding_path(ckpt.root, 0).parent.mkdir(exist_ok=True)
                for i in new:
                    atomic_write(embedding_path(ckpt.root, runs[i]), npz_bytes(embedding_arrays(cfg.modes, metrics, i)))
                    if path is not None:
                        lifetime.path_file(ckpt.root, runs[i]).parent.mkdir(exist_ok=True)
                        atomic_write(
                            lifetime.path_file(ckpt.root, runs[i]),
                            npz_bytes(lifetime.path_arrays(cfg, path, i, metrics["grid_p"][i, 0])),
                        )
            if only is None:
                ledger.save_finished(finished)
            else:
                ledger.save_group_finished(g, records, spent)
    finally:
        bar.close()
        ckpt.close()
    if only is not None:
        return {
            "runs": [r for r in finished if r["run"] in {run for g in only if g < len(plan) for run in plan[g].runs}]
        }
    for k, v in ledger.group_timings().items():
        timings[k] += v
    finished.sort(key=lambda r: (r["run"], cfg.modes.index(r["mode"])))
    if bad := non_finite(finished):
        log(
            f"warning: {len(bad)} recorded numbers are not finite, written as null: {', '.join(bad[:4])}"
            + (" ..." if len(bad) > 4 else "")
        )
    timings["total"] = time.perf_counter() - t_start
    results = {
        **identity,
        "versions": versions(),
        "plugins": plugin_records(cfg.plugins, chosen_components(cfg)),
        "devices": jax.device_count(),
        "processes": jax.process_count(),
        "platform": jax.default_backend(),
        "xla_flags": os.environ.get("XLA_FLAGS", ""),
        "cpu": devices.cpu_info()["model"],
        "cpu_flags": devices.cpu_info()["flags"],
        "precision": cfg.precision,
        "memory_estimate_gb": round(memory.estimate(cfg, group // jax.process_count())["total"] / 1e9, 2),
        "timings_s": {k: round(v, 3) for k, v in timings.items()},
        "alphas": [float(a) for a in np.asarray(alphas_profile(cfg))],
        "runs": finished,
        "median_runs": median_runs(finished, cfg.modes),
        "summary": summarise(finished, cfg.modes),
        "tests": claim_tests(finished),
    }
    if devices.is_main():
        embeddings = final_embeddings(ckpt.root, results["median_runs"])
        if lifetime.path_file(ckpt.root, 0).exists():
            shutil.copyfile(lifetime.path_file(ckpt.root, 0), out / lifetime.PATH_RUN0)
        log(f"results: {', '.join(str(p) for p in write_outputs(out, results, embeddings))}")
        drawn = embeddings[MEDIAN] or embeddings[EMBEDDING]
        log(f"figures: {', '.join(str(p) for p in plots.save_all(out, results, drawn))}")
    return results
