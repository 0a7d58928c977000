"""`python -m mjx_space.sweep`: the host loop over compiled chunks of training, with checkpoints.

Runs are trained in groups (one run per device by default, sharded over `jax.devices()` of every
process, several hosts joining through `--coordinator`; the modes of a run are vmapped). Between
chunks of epochs the host draws progress and saves an Orbax checkpoint; a finished group's results
go to checkpoints/runs.json. Everything is a pure function of the seed, so `--resume` regenerates
the group's data and continues from the checkpoint to the same numbers as an uninterrupted sweep.
"""

from __future__ import annotations

import argparse
import csv
import functools
import io
import json
import os
import platform
import shutil
import sys
import time
from importlib import metadata
from pathlib import Path
from typing import Any

from mjx_space import devices  # noqa: F401  (first: exposes the CPU cores before JAX starts)

import jax
import numpy as np
from jax.experimental import multihost_utils
from jax.sharding import NamedSharding, PartitionSpec

from mjx_space.config import DEFAULT_FILE, Config, ConfigError, load_config
from mjx_space.explore import MODES
from mjx_space.stats import claim_tests, format_tests
from mjx_space.train import TrainState, alphas_profile, make_train, run_subkeys

EXIT_CONFIG, EXIT_DIVERGED = 2, 3
METRICS = ("D0", "D10")


class Diverged(RuntimeError):
    """A training loss became NaN or infinite."""


def atomic_write(path: Path, data: str | bytes) -> None:
    """Write a file so that a crash leaves either the old or the new content, never half."""
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    with open(tmp, "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def versions() -> dict[str, str]:
    """Versions of Python and the packages that produce the numbers."""
    out = {"python": platform.python_version()}
    for pkg in ("jax", "jaxlib", "mujoco", "mujoco-mjx", "flax", "optax", "orbax-checkpoint", "numpy", "mjx_space"):
        try:
            out[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            pass
    return out


def is_main() -> bool:
    """Whether this process writes files and draws progress (the first of a multi-process run)."""
    return jax.process_index() == 0


def to_host(tree: Any) -> Any:
    """Numpy copies of arrays that may span several processes, the same on every process."""
    def one(x):
        if isinstance(x, jax.Array) and not x.is_fully_addressable:
            return multihost_utils.process_allgather(x, tiled=True)
        return np.asarray(x)
    return jax.tree.map(one, tree)


def run_key(seed: int, run: int) -> jax.Array:
    """The key of run `run`: independent of how runs are grouped, so results don't depend on devices."""
    return jax.random.fold_in(jax.random.PRNGKey(seed), run)


class Program:
    """The compiled pieces of one configuration, sharded over devices along the runs axis."""

    def __init__(self, cfg: Config, group: int):
        self.cfg, self.group = cfg, group
        self.train = make_train(cfg)
        self.mesh = devices.mesh()
        n_dev = self.mesh.devices.size
        spec = PartitionSpec("d") if group % n_dev == 0 else PartitionSpec()
        self.sharding = NamedSharding(self.mesh, spec)
        shard = lambda f: jax.jit(jax.shard_map(f, mesh=self.mesh, in_specs=spec, out_specs=spec, check_vma=False))
        t = self.train

        def data(keys):
            return jax.vmap(lambda k: t.data(run_subkeys(k)[0]))(keys)

        def init(keys):
            return jax.vmap(lambda k: t.init_modes(run_subkeys(k)[1]))(keys)

        self.data = shard(data)
        self.init = shard(init)
        # The metric runs on one device: its LAPACK calls (lstsq, SVD) from two device threads at
        # once were seen to deadlock on CPU. It is a small part of the time.
        self._evaluate = jax.jit(jax.vmap(jax.vmap(t.evaluate)))
        self._chunks: dict[int, Any] = {}
        self._shard = shard

    def chunk(self, n_epochs: int):
        """The compiled program for n_epochs more epochs of every (run, mode) of a group."""
        if n_epochs not in self._chunks:
            f = jax.vmap(jax.vmap(lambda s, d: self.train.chunk(s, d, n_epochs)))
            self._chunks[n_epochs] = self._shard(lambda sd: f(*sd))
        return self._chunks[n_epochs]

    def evaluate(self, params):
        """Metrics of every (run, mode) of a group, computed on this process's first device."""
        return self._evaluate(jax.device_put(to_host(params), jax.local_devices()[0]))

    def keys(self, runs: list[int], seed: int) -> jax.Array:
        """The runs' keys, laid out over the devices of every process."""
        host = np.stack([np.asarray(run_key(seed, r)) for r in runs])
        return jax.make_array_from_callback(host.shape, self.sharding, lambda index: host[index])


@functools.cache
def program(cfg: Config, group: int) -> Program:
    """The Program of (cfg, group), compiled once per process."""
    return Program(cfg, group)


def groups(cfg: Config, group: int) -> list[list[int]]:
    """Runs per group; the last group is padded with copies of its last run (dropped afterwards)."""
    runs = list(range(cfg.n_runs))
    out = [runs[i : i + group] for i in range(0, len(runs), group)]
    out[-1] = out[-1] + [out[-1][-1]] * (group - len(out[-1]))
    return out


def summarise(runs: list[dict], modes: tuple[str, ...]) -> dict:
    """Median and quartiles per mode and measure."""
    out = {}
    for mode in modes:
        out[mode] = {}
        for key in METRICS + ("final_loss",):
            v = np.array([r[key] for r in runs if r["mode"] == mode], float)
            out[mode][key] = {"median": float(np.median(v)), "q25": float(np.quantile(v, 0.25)),
                              "q75": float(np.quantile(v, 0.75)), "n": int(v.size)}
    return out


class Checkpoints:
    """Orbax checkpoints of the group in training, plus the finished runs and the sweep's identity."""

    def __init__(self, root: Path, identity: dict):
        import orbax.checkpoint as ocp

        self.ocp = ocp
        self.root = root
        self.root.mkdir(parents=True, exist_ok=True)
        self.identity = identity
        self.manager = ocp.CheckpointManager(
            (root / "state").resolve(), options=ocp.CheckpointManagerOptions(max_to_keep=2, create=True)
        )

    def check_identity(self) -> None:
        path = self.root / "meta.json"
        if path.exists():
            old = json.loads(path.read_text())
            if old != self.identity:
                raise ConfigError(f"{self.root}: these checkpoints are of another sweep "
                                  f"(experiment/config/seed differ); use another --out or drop --resume")
        if is_main():
            atomic_write(path, json.dumps(self.identity, indent=1))

    def finished(self) -> list[dict]:
        path = self.root / "runs.json"
        return json.loads(path.read_text()) if path.exists() else []

    def save_finished(self, runs: list[dict]) -> None:
        if is_main():
            atomic_write(self.root / "runs.json", json.dumps(runs))

    def latest(self) -> tuple[int, int] | None:
        """(group, epochs done) of the newest state checkpoint."""
        step = self.manager.latest_step()
        return None if step is None else divmod(step, 1_000_000)

    def save(self, group: int, epoch: int, state: TrainState) -> None:
        self.manager.save(group * 1_000_000 + epoch, args=self.ocp.args.StandardSave(state))
        self.manager.wait_until_finished()

    def restore(self, group: int, epoch: int, like: TrainState) -> TrainState:
        abstract = jax.tree.map(
            lambda x: jax.ShapeDtypeStruct(x.shape, x.dtype, sharding=x.sharding) if isinstance(x, jax.Array) else x, like
        )
        return self.manager.restore(group * 1_000_000 + epoch, args=self.ocp.args.StandardRestore(abstract))

    def close(self) -> None:
        self.manager.close()


def run_sweep(cfg: Config, out: Path, experiment: str = "custom", seed: int = 0, resume: bool = False,
              progress: bool = True, log=print) -> dict:
    """Run (or resume) a sweep and write its results into out; returns results.json's content."""
    from tqdm.auto import tqdm

    t_start = time.perf_counter()
    n_dev = jax.device_count()
    group = cfg.runs_per_step or n_dev
    identity = {"experiment": experiment, "config": cfg.to_dict(), "seed": seed}
    ckpt_dir = out / "checkpoints"
    if not resume and ckpt_dir.exists():
        if not (out / "results.json").exists():
            raise ConfigError(f"{out} holds an unfinished sweep: add --resume to continue it, "
                              f"or delete {ckpt_dir} to start again")
        if is_main():
            shutil.rmtree(ckpt_dir)
    if is_main():
        out.mkdir(parents=True, exist_ok=True)
        if not resume:
            (out / "results.json").unlink(missing_ok=True)
    if jax.process_count() > 1:
        multihost_utils.sync_global_devices("mjx_space.sweep: folder ready")
    ckpt = Checkpoints(ckpt_dir, identity)
    ckpt.check_identity()
    finished = ckpt.finished() if resume else []
    timings = {"data": 0.0, "train": 0.0, "metric": 0.0}
    prog = program(cfg, group)
    plan = groups(cfg, group)
    done_runs = {r["run"] for r in finished}
    latest = ckpt.latest() if resume else None
    bar = tqdm(total=len(plan) * cfg.n_epochs, unit="epoch", desc=experiment, disable=not (progress and is_main()), file=sys.stderr,
               dynamic_ncols=True)
    embedding = {}
    try:
        for g, runs in enumerate(plan):
            if all(r in done_runs for r in runs):
                bar.update(cfg.n_epochs)
                continue
            keys = prog.keys(runs, seed)
            t0 = time.perf_counter()
            data = jax.block_until_ready(prog.data(keys))
            timings["data"] += time.perf_counter() - t0
            saved = {"state": prog.init(keys), "losses": np.full((group, len(cfg.modes), cfg.n_epochs), np.nan, np.float32)}
            epoch = 0
            if latest is not None and latest[0] == g:
                epoch = latest[1]
                saved = ckpt.restore(g, epoch, saved)
                bar.update(epoch)
            state, curve = saved["state"], np.asarray(saved["losses"]).copy()
            t0 = time.perf_counter()
            while epoch < cfg.n_epochs:
                n = min(cfg.chunk_epochs, cfg.n_epochs - epoch)
                state, losses = prog.chunk(n)((state, data))
                losses = to_host(losses)
                bad = ~np.isfinite(losses)
                if bad.any():
                    i, j, k = map(int, np.argwhere(bad)[0])
                    raise Diverged(f"training diverged: run {runs[i]}, mode {cfg.modes[j]}: loss is "
                                   f"{losses[i, j, k]} at epoch {epoch + k + 1}")
                curve[..., epoch : epoch + n] = losses
                epoch += n
                ckpt.save(g, epoch, {"state": state, "losses": curve})
                bar.update(n)
                bar.set_postfix(loss=f"{losses[..., -1].mean():.4f}", runs=f"{runs[0]}-{runs[-1]}")
            timings["train"] += time.perf_counter() - t0
            t0 = time.perf_counter()
            metrics = to_host(prog.evaluate(state.params))
            timings["metric"] += time.perf_counter() - t0
            for i, r in enumerate(runs):
                if r in done_runs:
                    continue
                done_runs.add(r)
                finished.extend(_run_record(r, mode, metrics, curve, i, j) for j, mode in enumerate(cfg.modes))
                if r == 0:
                    embedding = {mode: metrics["h"][i, j] for j, mode in enumerate(cfg.modes)}
                    if is_main():
                        atomic_write(ckpt.root / "embedding_run0.npz", _npz(embedding))
            ckpt.save_finished(finished)
            del data
    finally:
        bar.close()
        ckpt.close()
    finished.sort(key=lambda r: (r["run"], MODES.index(r["mode"])))
    timings["total"] = time.perf_counter() - t_start
    results = {
        **identity,
        "versions": versions(),
        "devices": n_dev,
        "processes": jax.process_count(),
        "platform": jax.default_backend(),
        "timings_s": {k: round(v, 3) for k, v in timings.items()},
        "alphas": [float(a) for a in np.asarray(alphas_profile(cfg))],
        "runs": finished,
        "summary": summarise(finished, cfg.modes),
        "tests": claim_tests(finished),
    }
    if not embedding:
        embedding = _embedding_of_run0(cfg, out)
    if is_main():
        write_outputs(out, results, embedding, log)
    return results


def _run_record(run: int, mode: str, metrics: dict, curve: np.ndarray, i: int, j: int) -> dict:
    rec = {"run": run, "mode": mode, "D0": float(metrics["D0"][i, j]), "D10": float(metrics["D10"][i, j]),
           "final_loss": float(curve[i, j, -1]), "losses": [float(x) for x in curve[i, j]]}
    for key in ("profile", "sv_h", "sv_w_t", "sv_w_tp1"):
        rec[key] = [float(x) for x in metrics[key][i, j]]
    return rec


def _embedding_of_run0(cfg: Config, out: Path) -> dict:
    """Run 0's h on the grid, kept from an earlier session when the sweep resumed after it."""
    path = out / "checkpoints" / "embedding_run0.npz"
    if path.exists():
        with np.load(path) as z:
            return {m: z[m] for m in cfg.modes if m in z}
    return {}


def _npz(arrays: dict) -> bytes:
    b = io.BytesIO()
    np.savez(b, **arrays)
    return b.getvalue()


def write_outputs(out: Path, results: dict, embedding: dict, log=print) -> None:
    """results.json, results.csv, the run-0 embedding and the figures, each written atomically."""
    from mjx_space import plots

    atomic_write(out / "results.json", json.dumps(results, indent=1))
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["run", "mode", "D0", "D10", "final_loss"])
    for r in results["runs"]:
        w.writerow([r["run"], r["mode"], f"{r['D0']:.6f}", f"{r['D10']:.6f}", f"{r['final_loss']:.6f}"])
    atomic_write(out / "results.csv", buf.getvalue())
    if embedding:
        atomic_write(out / "embedding_run0.npz", _npz(embedding))
    written = plots.save_all(out, results, embedding)
    log(f"results: {out / 'results.json'}, {out / 'results.csv'}")
    log("figures: " + ", ".join(str(p) for p in written))


def format_summary(results: dict) -> str:
    """A small table of medians and quartiles per mode."""
    lines = [f"{'mode':8s} {'D0 median [q25, q75]':>28s} {'D10 median [q25, q75]':>28s}"]
    for mode, s in results["summary"].items():
        cell = lambda k: f"{s[k]['median']:.4f} [{s[k]['q25']:.4f}, {s[k]['q75']:.4f}]"
        lines.append(f"{mode:8s} {cell('D0'):>28s} {cell('D10'):>28s}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Command line entry point."""
    parser = argparse.ArgumentParser(prog="python -m mjx_space.sweep", description=__doc__.split("\n")[0])
    parser.add_argument("--experiment", default="quick", help="experiment name in the config file (default: quick)")
    parser.add_argument("--config", type=Path, default=DEFAULT_FILE, help="experiments YAML file")
    parser.add_argument("--out", type=Path, default=None, help="output folder (default: runs/EXPERIMENT)")
    parser.add_argument("--seed", type=int, default=0, help="PRNG seed (default 0)")
    parser.add_argument("--resume", action="store_true", help="continue from the checkpoints in --out")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    dist = parser.add_argument_group("several hosts (jax.distributed; run the same command on each)")
    dist.add_argument("--coordinator", help="HOST:PORT of process 0, or 'auto' (Slurm, Open MPI, TPU)")
    dist.add_argument("--num-processes", type=int, help="how many processes take part")
    dist.add_argument("--process-id", type=int, help="this process's index, 0 to N-1")
    args = parser.parse_args(argv)
    try:
        cfg = load_config(args.experiment, args.config)
        try:
            devices.initialize_distributed(args.coordinator, args.num_processes, args.process_id)
        except ValueError as e:
            raise ConfigError(str(e)) from None
        out = args.out or Path("runs") / args.experiment
        if args.resume and not (out / "checkpoints" / "meta.json").exists():
            raise ConfigError(f"--resume: no checkpoints in {out / 'checkpoints'}")
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_CONFIG
    try:
        results = run_sweep(cfg, out, args.experiment, args.seed, args.resume, progress=not args.no_progress)
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_CONFIG
    except Diverged as e:
        print(f"error: {e}; finished runs are kept in {out / 'checkpoints'}", file=sys.stderr)
        return EXIT_DIVERGED
    if is_main():
        print(format_summary(results))
        print("paired Wilcoxon signed-rank tests of the paper's claims:")
        print(format_tests(results["tests"]))
        print(f"wall time: {results['timings_s']['total']:.1f} s on {results['devices']} device(s)"
              f"{f' in {jax.process_count()} processes' if jax.process_count() > 1 else ''}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
