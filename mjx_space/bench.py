"""`python -m mjx_space.bench`: throughput of each stage on this machine (medians of repeated runs)."""

from __future__ import annotations

import argparse
import glob
import gzip
import json
import os
import re
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
import optax

import mjx_space as ms
from mjx_space import devices, projection
from mjx_space.config import PRECISIONS, Config, ConfigError, make_config
from mjx_space.devices import group_size, over_runs, put_runs, use_cpu_cores
from mjx_space.experiments import load_config
from mjx_space.explore import grid_positions
from mjx_space.loop import run_sweep
from mjx_space.metric import dissimilarity_split
from mjx_space.projection import epoch_samples
from mjx_space.run import Program, program


def median_seconds(fn: Callable[[], object], repeats: int = 5) -> float:
    """Median wall time of fn() after one warm-up call (which compiles)."""
    jax.block_until_ready(fn())
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        jax.block_until_ready(fn())
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def bench_render(n: int = 16384, repeats: int = 5) -> float:
    """Images/s of `render` at 16 x 16 with shadows, one room, eyes spread over the reachable area, split over every
    device."""
    room = ms.sample_room(jax.random.key(0))
    eyes = np.random.default_rng(0).uniform(-3.0, 3.0, (n, 2)).astype(np.float32)
    render = devices.over_batch(ms.render, (1,))
    return n / median_seconds(lambda: render(room, eyes), repeats)


def bench_render_3d(n: int = 16384, repeats: int = 5) -> float:
    """Images/s of `render` as `bench_render`, the eyes at heights drawn between the objects' tops and the walls' (a
    SensorPose)."""
    room = ms.sample_room(jax.random.key(0))
    rng = np.random.default_rng(0)
    eyes = ms.SensorPose(
        rng.uniform(-3.0, 3.0, (n, 2)).astype(np.float32), rng.uniform(1.0, 1.95, n).astype(np.float32)
    )
    render = devices.over_batch(ms.render, (1,))
    return n / median_seconds(lambda: render(room, eyes), repeats)


def bench_kinematics(n: int = 262144, repeats: int = 5) -> float:
    """States/s of `sensor_position` (MJX kinematics), split over every device."""
    rng = np.random.default_rng(0)
    m = rng.uniform(-1, 1, (n, 4)).astype(np.float32)
    base = rng.uniform(-1.5, 1.5, (n, 2)).astype(np.float32)
    kinematics = devices.over_batch(ms.sensor_position, (0, 1))
    return n / median_seconds(lambda: kinematics(m, base), repeats)


class Group(NamedTuple):
    """One group of an experiment ready to train: the sweep's compiled program, its initial state and its data."""

    prog: Program
    state: object
    data: object


def training_group(experiment: str = "paper", precision: str | None = None, data: object | None = None) -> Group:
    """One group of `experiment` at its full size (its data per run, one run per device), as the sweep trains it.

    precision None: the experiment's. data: an earlier group's data of the same experiment (the data do
    not depend on the precision), so that both precisions are timed on the same transitions.
    """
    cfg = load_config(experiment)
    prog = program(cfg.replace(precision=precision) if precision else cfg, group_size(cfg.runs_per_step))
    keys = prog.keys(list(range(prog.group)), seed=0)
    data = jax.block_until_ready(prog.data(keys)) if data is None else data
    return Group(prog, prog.start(keys), data)


def bench_train(group: Group, repeats: int = 3) -> float:
    """Training samples/s of a group, aggregated over its runs and modes: the median of `repeats` epochs after one that
    compiles.

    One epoch per timed call of the sweep's own compiled chunk (the sweep runs chunk_epochs of them per call).
    """
    chunk = group.prog.chunk(1)
    return epoch_samples(group.prog) / median_seconds(lambda: chunk((group.state, group.data)), repeats)


PROFILE_PARTS = (
    "products",
    "casts",
    "layout copies",
    "element-wise, forward",
    "element-wise, backward",
    "optimiser (Adam)",
    "batch gather",
    "shuffle and other",
)


def _hlo_ops(hlo: str) -> dict[str, tuple[str, str, bool]]:
    """Each instruction of an optimised HLO module: name -> (opcode, JAX op_name, whether it computes a product)."""
    bodies = {m.group(1): m.group(2) for m in re.finditer(r"^%([\w.\-]+) [^\n]*\{\n(.*?)^\}", hlo, re.M | re.S)}
    ops = {}
    for line in hlo.splitlines():
        m = re.match(r"\s*(?:ROOT )?%([\w.\-]+) = \S+ ([\w\-]+)\(", line)
        if not m:
            continue
        called = re.search(r"calls=%([\w.\-]+)", line)
        body = bodies.get(called.group(1), "") if called else ""
        product = m.group(2) == "dot" or " dot(" in body or ("custom-call" in line and "matmul" in line)
        op_name = re.search(r'op_name="([^"]+)"', line)
        ops[m.group(1)] = (m.group(2), op_name.group(1) if op_name else "", product)
    return ops


def _part(opcode: str, op_name: str, product: bool, name: str) -> str:
    """Which part of a training step an HLO instruction belongs to (PROFILE_PARTS), from its opcode and JAX op_name."""
    if product:
        return "products"
    if op_name.endswith("convert_element_type"):
        return "casts"
    if opcode in ("copy", "transpose") or name.startswith(("bitcast_bitcast_fusion", "copy", "transpose")):
        return "layout copies"
    if "_shuffle" in op_name or opcode in ("sort", "while"):
        return "shuffle and other"
    if opcode in ("gather", "dynamic-slice") or "gather" in name:
        return "batch gather"
    if "transpose(jvp(" in op_name:
        return "element-wise, backward"
    if "jvp(" in op_name:
        return "element-wise, forward"
    return "optimiser (Adam)" if op_name else "shuffle and other"


def profile_step(experiment: str = "paper", precision: str | None = None) -> dict:
    """Where a training step's time goes at `experiment`'s sizes, per device, from XLA's own profile.

    Runs one epoch of one group of the experiment at its full size as the sweep does (one run per device, its modes
    vmapped) under `jax.profiler`, reads the time of every executed HLO instruction from the trace, and sorts the
    instructions by the JAX operation they came from (their op_name): products (dot fusions), casts
    (convert_element_type), layout copies (copies and transposes), element-wise work of the forward and the backward
    pass, the optimiser (what is neither: Adam's update), the batch's gather, and the rest (the per-epoch shuffle, loop
    control). Milliseconds per step and device."""

    prog, state, data = training_group(experiment, precision)
    cfg, n_steps = prog.cfg, prog.train.steps_per_epoch
    chunk = prog.chunk(1)
    wall = median_seconds(lambda: chunk((state, data)), 3)
    ops = _hlo_ops(chunk.lower((state, data)).compile().as_text())
    with tempfile.TemporaryDirectory() as tmp:
        jax.profiler.start_trace(tmp, create_perfetto_trace=True)
        jax.block_until_ready(chunk((state, data)))
        jax.profiler.stop_trace()
        trace = json.load(gzip.open(sorted(glob.glob(f"{tmp}/**/*.trace.json.gz", recursive=True))[-1]))
    spent, each = dict.fromkeys(PROFILE_PARTS, 0.0), {}
    for e in trace["traceEvents"]:
        name = e.get("args", {}).get("hlo_op")
        if e.get("ph") == "X" and name in ops:
            spent[_part(*ops[name], name)] += e["dur"] / 1e3
            each[name] = each.get(name, 0.0) + e["dur"] / 1e3
    n_dev = jax.local_device_count()
    per_step = {k: round(v / n_steps / n_dev, 3) for k, v in spent.items()}
    largest = [
        {
            "instruction": name,
            "part": _part(*ops[name], name),
            "op_name": ops[name][1][-120:],
            "ms_per_step": round(t / n_steps / n_dev, 3),
        }
        for name, t in sorted(each.items(), key=lambda kv: -kv[1])[:12]
    ]
    return {
        "ms_per_step": per_step,
        "largest": largest,
        "ms_per_step_ops_total": round(sum(per_step.values()), 3),
        "ms_per_step_wall": round(1e3 * wall / n_steps, 3),
        "samples_per_s": round(epoch_samples(prog) / wall),
        "experiment": experiment,
        "steps": n_steps,
        "precision": devices.precision_for(cfg.precision),
        **machine(),
    }


def format_profile(p: dict) -> str:
    """The profile as a small table."""
    total = p["ms_per_step_ops_total"]
    lines = [
        (
            f"one training step of `{p['experiment']}`, per device ({p['devices']} {p['platform']} device(s),"
            f" {p['cpu']}, {p['precision']}): {p['ms_per_step_wall']:.2f} ms wall, {p['samples_per_s']:,} samples/s"
        ),
        f"{'part':24s} {'ms/step':>8s} {'share':>6s}",
    ]
    lines += [f"{k:24s} {v:8.3f} {100 * v / total:5.0f}%" for k, v in p["ms_per_step"].items()]
    lines.append(f"{'sum of the ops':24s} {total:8.3f}")
    lines.append(
        "the largest instructions (ms per step): "
        + "; ".join(f"{x['instruction']} ({x['part']}) {x['ms_per_step']:.3f}" for x in p.get("largest", [])[:6])
    )
    return "\n".join(lines)


ENCODER = ((5, 150), (150, 100), (100, 50), (50, 3))
PREDICTOR = ((6, 200), (768, 200), (200, 150), (150, 100), (100, 768))


def floor(repeats: int = 5, steps: int = 50) -> dict:
    """What one training step cannot go below here: its products alone, and one pass over Adam's state.

    On every device at once, as the sweep trains (one run per device, three modes): (1) the
    forward and both backward products of the paper's layers for batch 128 (the encoder on m_t and
    m_t+1 together, no input gradients for m and the pixels), with operands already cast and laid
    out row-major and float32 accumulation, nothing else, in bfloat16 and in float32; (2) one pass that reads the
    parameters, gradients and both Adam moments (float32) and writes one array: less than any Adam
    update moves, which writes three; (3) optax's Adam update and apply, as the sweep runs it.
    Milliseconds per step and device, and the samples/s that (1) + (2) would leave at most at this
    machine's default precision (`devices.precision_for`).
    """

    n_dev, batch, n_modes = jax.device_count(), 128, 3
    rng = np.random.default_rng(0)
    layers = [(2 * batch, k, n) for k, n in ENCODER] + [(batch, k, n) for k, n in PREDICTOR]
    no_dx = {
        0,
        len(ENCODER),
        len(ENCODER) + 1,
    }  # m's layer, and the first predictor layer's two inputs (h's part is tiny)
    operands = lambda dtype: [
        tuple(
            jnp.asarray(rng.standard_normal((n_modes, *shape)), dtype)
            for shape in ((b, k), (k, n), (b, n), (k, b), (n, k))
        )
        for b, k, n in layers
    ]
    dot = lambda a, b: jnp.matmul(a, b, preferred_element_type=jnp.float32)

    def products(ops, acc):
        """The step's products; acc ties each repetition to the last so none is hoisted out of the loop."""
        ops = jax.lax.optimization_barrier((ops, acc))[0]
        out = []
        for i, (x, w, dy, x_t, w_t) in enumerate(ops):
            out += [dot(x, w), dot(x_t, dy)] + ([] if i in no_dx else [dot(dy, w_t)])
        return ops, acc + sum(o[0, 0, 0] for o in out)

    biases = [n for _, n in ENCODER] + [
        n for _, n in PREDICTOR[1:]
    ]  # the first predictor layer's two kernels share one
    shapes = [(k, n) for k, n in ENCODER + PREDICTOR] + [(n,) for n in biases]
    tree = [jnp.asarray(rng.standard_normal((n_modes, *s)), jnp.float32) for s in shapes]
    tx = optax.adam(1e-3)

    def traffic(p, g, m, v):
        return [a + b + c + d for a, b, c, d in zip(p, g, m, v)], g, m, v

    def adam(p, g, opt):
        up, opt = jax.vmap(tx.update)(g, opt, p)
        return optax.apply_updates(p, up), g, opt

    def repeated(step):
        return lambda carry: jax.lax.fori_loop(0, steps, lambda _, c: step(*c), carry)

    everywhere = lambda xs: jax.tree.map(lambda x: put_runs(np.broadcast_to(np.asarray(x), (n_dev, *x.shape))), xs)
    timings = {}
    for name, step, carry in (
        ("products, bfloat16", products, (operands(jnp.bfloat16), jnp.float32(0))),
        ("products, float32", products, (operands(jnp.float32), jnp.float32(0))),
        ("Adam's state, one pass", traffic, (tree, tree, tree, tree)),
        ("optax Adam", adam, (tree, tree, jax.vmap(tx.init)(tree))),
    ):
        f, a = over_runs(jax.vmap(repeated(step))), everywhere(carry)
        timings[name] = round(1e3 * median_seconds(lambda f=f, a=a: f(a), repeats) / steps, 3)
    default = devices.precision_for("auto")
    bound = timings[f"products, {default}"] + timings["Adam's state, one pass"]
    return {
        "ms_per_step": timings,
        "parameters_per_device": int(sum(x.size for x in tree)),
        "samples_per_s_at_most": round(n_dev * n_modes * batch / (bound / 1e3)),
        "precision": default,
        **machine(),
    }


def format_floor(f: dict) -> str:
    """The floor as a few lines."""
    lines = [
        f"one training step's floor, per device ({f['devices']} {f['platform']} device(s) at once, "
        f"{f['parameters_per_device']:,} parameters each):"
    ]
    lines += [f"{k:24s} {v:8.3f} ms" for k, v in f["ms_per_step"].items()]
    lines.append(
        f"products in {f['precision']} + one pass over Adam's state leave at most {f['samples_per_s_at_most']:,}"
        " samples/s"
    )
    return "\n".join(lines)


def bench_metric(repeats: int = 7) -> float:
    """Milliseconds for one D_alpha on the 2401-state grid, its pairs split over every device
    (`metric.dissimilarity_split`).
    """

    _, p = grid_positions()
    h = jax.random.normal(jax.random.key(0), (p.shape[0], 3))
    return 1e3 * median_seconds(lambda: dissimilarity_split(h, p, 0.0), repeats)


def project(experiment: str = "paper", log=print, precision: str | None = None) -> dict:
    """`projection.project` of an experiment (precision None: the experiment's), with its name and this machine."""
    cfg = load_config(experiment)
    cfg = cfg.replace(precision=precision) if precision else cfg
    return {"experiment": experiment, **projection.project(cfg, log), **machine()}


def format_projection(p: dict) -> str:
    """The projection as a small table of stages."""
    total = p["projected_s"]["total"]
    lines = [
        (
            f"projection of `{p['experiment']}`: {p['groups']} groups of {p['runs_per_group']} run(s) on {p['devices']}"
            f" {p['platform']} device(s) ({p['cpu']}); training in {p['precision']} at {p['train_samples_per_s']:,}"
            " samples/s"
        ),
        f"{'stage':10s} {'measured once':>14s} {'whole sweep':>12s} {'share':>6s}",
    ]
    once = {
        "compile": p["seconds"]["compile"],
        "data": p["seconds"]["data"],
        "train": p["seconds"]["epoch"],
        "metric": p["seconds"]["metric"],
    }
    for k, v in p["projected_s"].items():
        if k != "total":
            unit = " /epoch" if k == "train" else (" /group" if k in ("data", "metric") else "")
            lines.append(f"{k:10s} {once[k]:>7.1f} s{unit:7s} {v / 60:>8.1f} min {100 * v / total:>5.0f}%")
    lines.append(f"{'total':10s} {'':>14s} {total / 60:>8.1f} min")
    return "\n".join(lines)


def machine() -> dict:
    """What a figure was measured on: the CPU (model, the flags that decide its speed), XLA's flags, the devices."""
    cpu = devices.cpu_info()
    return {
        "cpu": cpu["model"],
        "cpu_flags": cpu["flags"],
        "xla_flags": os.environ.get("XLA_FLAGS", ""),
        "devices": jax.device_count(),
        "platform": jax.default_backend(),
    }


def run(repeats: int = 5, train_at: str = "paper", log=print) -> dict:
    """Every stage's figure, with the machine it was measured on; training at `train_at`'s sizes in both precisions.

    Training is timed on one group of `train_at` at its full size (the paper's: 100,000 transitions a
    run), as the sweep trains: the figure a sweep of it runs at, not a small problem's that fits in cache.
    """
    out = {"render_images_per_s": round(bench_render(repeats=repeats))}
    log(f"render: {out['render_images_per_s']:,} images/s")
    out["render_3d_images_per_s"] = round(bench_render_3d(repeats=repeats))
    log(f"render, eyes at any height: {out['render_3d_images_per_s']:,} images/s")
    out["kinematics_states_per_s"] = round(bench_kinematics(repeats=repeats))
    log(f"kinematics: {out['kinematics_states_per_s']:,} states/s")
    out["metric_ms_2401"] = round(bench_metric(repeats=repeats + 2), 2)
    log(f"metric: {out['metric_ms_2401']} ms")
    data = None
    for precision in PRECISIONS:
        group = training_group(train_at, precision, data)
        data = group.data
        out[f"train_samples_per_s_{precision}"] = round(bench_train(group, repeats=max(3, repeats // 2)))
        log(f"training in {precision} at {train_at}'s sizes: {out[f'train_samples_per_s_{precision}']:,} samples/s")
        del group
    default = devices.precision_for(Config().precision)
    out["train_samples_per_s"] = out[f"train_samples_per_s_{default}"]
    return {**out, "precision": default, "train_at": train_at, "repeats": repeats, **machine()}


SCALING_BASE = {"n_runs": 2, "n_rooms": 10, "n_transitions": 1000, "n_epochs": 4, "chunk_epochs": 4, "n_alphas": 5}
SCALING_AXES = {"n_runs": (2, 4, 8), "n_transitions": (1000, 2000, 4000), "n_epochs": (4, 8, 16)}


def precision_speed(argv: list[str]) -> int:
    """`bench precision [--at paper] [--epochs 6]`: which precision trains faster here, both precisions' epochs of one
    group of the experiment at full size alternated in one process (bfloat16 first, then float32 first, ...), so the
    machine's drift falls on both alike; one JSON line per precision (`devices.precision_for("auto")` follows these)."""
    parser = argparse.ArgumentParser(prog="python -m mjx_space.bench precision", description=precision_speed.__doc__)
    parser.add_argument("--at", default="paper", help="the experiment whose sizes are timed (default: paper)")
    parser.add_argument("--epochs", type=int, default=6, help="timed epochs per precision (default 6)")
    args = parser.parse_args(argv)
    devices.use_cpu_cores()
    groups, data = {}, None
    for precision in PRECISIONS:
        groups[precision] = training_group(args.at, precision, data)
        data = groups[precision].data
    chunks = {p: g.prog.chunk(1) for p, g in groups.items()}
    states = {p: jax.block_until_ready(chunks[p]((g.state, data)))[0] for p, g in groups.items()}
    times = {p: [] for p in groups}
    for e in range(args.epochs):
        for p in PRECISIONS if e % 2 else PRECISIONS[::-1]:
            t0 = time.perf_counter()
            states[p], _ = jax.block_until_ready(chunks[p]((states[p], data)))
            times[p].append(round(time.perf_counter() - t0, 2))
    tiny = np.finfo(np.float32).tiny
    for p, g in groups.items():
        leaves = [x for x in jax.tree.leaves(devices.to_host(states[p].opt_state)) if x.dtype == np.float32]
        samples = g.prog.group * len(g.prog.cfg.modes) * g.prog.train.steps_per_epoch * g.prog.cfg.batch_size
        print(
            json.dumps(
                {
                    "precision": p,
                    "experiment": args.at,
                    "epoch_s": times[p],
                    "median_s": float(np.median(times[p])),
                    "samples_per_s": round(samples / np.median(times[p])),
                    "subnormal_in_adam_state": sum(int(np.sum((np.abs(x) < tiny) & (x != 0))) for x in leaves),
                    "cpu": devices.cpu_info()["model"],
                    "cpu_flags": devices.cpu_info()["flags"],
                }
            ),
            flush=True,
        )
    return 0


def render_3d_speed(argv: list[str]) -> int:
    """`bench render-3d [PAIRS]`: the camera with eyes at any height against eyes at 1.6 m, `bench_render` and
    `bench_render_3d` alternated PAIRS times (default 15), each pair and the median ratio printed (3-D over planar)."""
    parser = argparse.ArgumentParser(prog="python -m mjx_space.bench render-3d", description=render_3d_speed.__doc__)
    parser.add_argument("pairs", type=int, nargs="?", default=15, help="alternated pairs (default 15)")
    pairs = parser.parse_args(argv).pairs
    devices.use_cpu_cores()
    rows = []
    for _ in range(pairs):
        a, b = bench_render(repeats=5), bench_render_3d(repeats=5)
        rows.append((a, b))
        print(f"planar {a:,.0f}  3-D {b:,.0f} images/s  ratio {b / a:.3f}", flush=True)
    print(
        f"median: planar {statistics.median(a for a, _ in rows):,.0f}, 3-D {statistics.median(b for _, b in rows):,.0f}"
        f" images/s, ratio {statistics.median(b / a for a, b in rows):.3f} ({devices.cpu_info()['model']})"
    )
    return 0


def _scaling_sweep(overrides: dict) -> dict:
    """Stage timings (s) of the second of two identical sweeps."""
    cfg = make_config({**SCALING_BASE, **overrides})
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(2):
            res = run_sweep(cfg, Path(tmp) / str(i), "scaling", progress=False, log=lambda *_: None)
    return res["timings_s"] | {"devices": res["devices"]}


def scaling(argv: list[str]) -> int:
    """`bench scaling [--out docs/scaling]`: how the sweep's cost grows with runs, transitions per room and epochs
    (three sizes each; the second of two identical sweeps reported, so compilation is left out); scaling.json and a
    Markdown table of seconds per stage and time ratio beside size ratio (equal ratios: linear growth)."""
    parser = argparse.ArgumentParser(prog="python -m mjx_space.bench scaling", description=scaling.__doc__)
    parser.add_argument("--out", type=Path, default=Path("docs/scaling"))
    args = parser.parse_args(argv)
    use_cpu_cores()
    rows = []
    for axis, sizes in SCALING_AXES.items():
        for size in sizes:
            t = _scaling_sweep({axis: size})
            rows.append({"axis": axis, "size": size, **t})
            print(json.dumps(rows[-1]), flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "scaling.json").write_text(json.dumps({"base": SCALING_BASE, "rows": rows}, indent=1))
    print("\n| varied | size | data s | train s | metric s | total s | size ratio | time ratio |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        base = next(b for b in rows if b["axis"] == r["axis"] and b["size"] == SCALING_AXES[r["axis"]][0])
        print(
            f"| {r['axis']} | {r['size']:,} | {r['data']:.1f} | {r['train']:.1f} | {r['metric']:.1f} | "
            f"{r['total']:.1f} | {r['size'] / base['size']:.0f}x | {r['total'] / base['total']:.2f}x |"
        )
    return 0


SUBCOMMANDS = {"precision": precision_speed, "render-3d": render_3d_speed, "scaling": scaling}


def main(argv: list[str] | None = None) -> int:
    """Command line entry point: the stages, or one of SUBCOMMANDS (`python -m mjx_space.bench precision --help`)."""
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] in SUBCOMMANDS:
        return SUBCOMMANDS[argv[0]](argv[1:])
    parser = argparse.ArgumentParser(
        prog="python -m mjx_space.bench",
        description=__doc__,
        epilog="subcommands: precision (which precision trains faster), render-3d (eyes at any height against 1.6 m), "
        "scaling (how a sweep's cost grows); each has --help",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument(
        "--cpu-devices", type=int, metavar="N", help="CPU cores exposed as JAX devices (default: every core)"
    )
    parser.add_argument("--repeats", type=int, default=5, help="timed runs per stage (median)")
    parser.add_argument(
        "--profile", action="store_true", help="instead: one training step taken apart (ms per step per device)"
    )
    parser.add_argument(
        "--floor",
        action="store_true",
        help="instead: what a training step cannot go below here (its products alone, one pass over Adam's state)",
    )
    parser.add_argument(
        "--project",
        metavar="EXPERIMENT",
        help="instead: time one group of EXPERIMENT at full size and project the whole sweep",
    )
    parser.add_argument(
        "--at",
        metavar="EXPERIMENT",
        default="paper",
        help="the experiment whose sizes training and --profile are timed at (default: paper)",
    )
    parser.add_argument(
        "--precision",
        choices=PRECISIONS,
        help="for --profile and --project: train in this precision (default: the experiment's)",
    )
    parser.add_argument(
        "--no-compile-cache", action="store_true", help="compile every program anew (default: the persistent cache)"
    )
    args = parser.parse_args(argv)
    if args.no_compile_cache:
        os.environ[devices.CACHE_ENV] = "off"
    if args.repeats < 1:
        parser.error("--repeats: expected a positive integer")
    if args.cpu_devices is not None and args.cpu_devices < 1:
        parser.error(f"--cpu-devices: expected N >= 1, got {args.cpu_devices}")
    quiet = (lambda *_: None) if args.json else (lambda line: print(line, file=sys.stderr))
    try:
        load_config(args.project or args.at)
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    use_cpu_cores(args.cpu_devices)
    try:
        if args.profile:
            result = profile_step(args.at, args.precision)
            text = format_profile(result)
        elif args.floor:
            result = floor(args.repeats)
            text = format_floor(result)
        elif args.project:
            result = project(args.project, log=quiet, precision=args.precision)
            text = format_projection(result)
        else:
            result = run(args.repeats, args.at, log=quiet)
            text = "\n".join(
                f"{k:30s} {v:>14,}" if isinstance(v, int) else f"{k:30s} {v!s:>14}" for k, v in result.items()
            )
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(json.dumps(result) if args.json else text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
