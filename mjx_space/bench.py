"""`python -m mjx_space.bench`: throughput of each stage on this machine (medians of repeated runs)."""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from typing import Callable

import jax
import numpy as np

import mjx_space as ms
from mjx_space.config import Config, ConfigError, load_config, make_config
from mjx_space.devices import group_size, use_cpu_cores
from mjx_space.run import groups, program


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
    """Images/s of `render` at 16 x 16 with shadows, one room, eyes spread over the reachable area."""
    room = ms.sample_room(jax.random.key(0))
    eyes = np.random.default_rng(0).uniform(-3.0, 3.0, (n, 2)).astype(np.float32)
    return n / median_seconds(lambda: ms.render(room, eyes), repeats)


def bench_kinematics(n: int = 262144, repeats: int = 5) -> float:
    """States/s of `sensor_position` (MJX kinematics)."""
    rng = np.random.default_rng(0)
    m = rng.uniform(-1, 1, (n, 4)).astype(np.float32)
    base = rng.uniform(-1.5, 1.5, (n, 2)).astype(np.float32)
    return n / median_seconds(lambda: ms.sensor_position(m, base), repeats)


def bench_train(precision: str | None = None, n_transitions: int = 12_800, repeats: int = 3) -> float:
    """Training samples/s, aggregated over the runs (one per device) and modes trained together.

    Uses the sweep's own compiled program on real exploration data; one epoch per timed call.
    precision None: the default precision (Config).
    """
    prog = program(make_config({"n_rooms": 1, "n_transitions": n_transitions,
                                "precision": precision or Config().precision}), jax.device_count())
    keys = prog.keys(list(range(prog.group)), seed=0)
    data = jax.block_until_ready(prog.data(keys))
    state, chunk = prog.start(keys), prog.chunk(1)
    return _epoch_samples(prog) / median_seconds(lambda: chunk((state, data)), repeats)


def _epoch_samples(prog) -> int:
    """Training samples in one epoch of a group: runs x modes x steps x batch."""
    return prog.group * len(prog.cfg.modes) * prog.train.steps_per_epoch * prog.cfg.batch_size


def _products(cfg: Config) -> list[tuple[int, int, int, str]]:
    """(rows, inner, columns, kind) of every matrix product of one training step of one mode.

    kind: "fwd" (x @ w), "dw" (x^T @ dy: x transposed) or "dx" (dy @ w^T: w transposed).
    """
    from mjx_space.model import ENCODER_HIDDEN, PREDICTOR_HIDDEN

    b, dim_s = cfg.batch_size, 3 * cfg.resolution**2
    n_in = {"paper": 4, "reference": 5, "unwrapped": 5, "cos_sin": 6}[cfg.motor_input]
    enc = list(zip((n_in, *ENCODER_HIDDEN), (*ENCODER_HIDDEN, cfg.dim_h)))
    pred = list(zip((2 * cfg.dim_h, *PREDICTOR_HIDDEN), (*PREDICTOR_HIDDEN, dim_s)))
    layers = ([(2 * b, k, n, i > 0) for i, (k, n) in enumerate(enc)] + [(b, k, n, True) for k, n in pred]
              + [(b, dim_s, PREDICTOR_HIDDEN[0], False)])  # the first predictor layer's data part: no input gradient
    out = []
    for rows, k, n, needs_dx in layers:
        out += [(rows, k, n, "fwd"), (k, rows, n, "dw")] + ([(rows, n, k, "dx")] if needs_dx else [])
    return out


def profile_step(n_steps: int = 100, repeats: int = 3, precision: str | None = None) -> dict:
    """Milliseconds per training step at the paper's settings, per device, taken apart by leaving work out.

    Every variant is a lax.scan of n_steps steps, one run per device and its modes vmapped, as the
    sweep trains: `step` the real step (forward, backward, Adam: `make_train`'s epoch);
    `grad` forward and backward with the parameters moved by p - lr g instead of Adam; `products`
    the step's matrix products alone (`_products`), bfloat16 operands cast and laid out once
    outside the loop; `products_in_step` the same with the float32 -> bfloat16 casts and row-major
    copies inside it. Shares: products; casts and copies (products_in_step - products); other
    element-wise work (grad - products_in_step); the optimiser (step - grad).
    """
    import jax.numpy as jnp

    from mjx_space import devices
    from mjx_space.model import transposed

    cfg = make_config({"n_rooms": 1, "n_transitions": n_steps * 128, "precision": precision or Config().precision})
    prog = program(cfg, jax.device_count())
    t = prog.train
    keys = prog.keys(list(range(prog.group)), seed=0)
    data = jax.block_until_ready(prog.data(keys))
    state = prog.start(keys)
    n_modes = len(cfg.modes)
    step_s = median_seconds(lambda: prog.chunk(1)((state, data)), repeats)

    def grad_epoch(st, d):
        def body(params, idx):
            g = jax.grad(t.loss)(params, d.m_t[idx], d.s_t[idx], d.m_tp1[idx], d.s_tp1[idx])
            return jax.tree.map(lambda p, gi: p - cfg.lr * gi, params, g), None
        return jax.lax.scan(body, st.params, t.batches(st))[0]

    grad_prog = devices.over_runs(jax.vmap(jax.vmap(grad_epoch)))
    grad_s = median_seconds(lambda: grad_prog(state, data), repeats)

    shapes = _products(cfg)
    dtype = jnp.bfloat16 if cfg.precision == "bfloat16" else jnp.float32

    def product_loop(in_step: bool):
        def run(key):
            ks = jax.random.split(key, 2 * len(shapes))
            ops = []
            for i, (m, k, n, kind) in enumerate(shapes):
                a = jax.random.normal(ks[2 * i], (n_modes, k, m) if kind == "dw" else (n_modes, m, k))
                b = jax.random.normal(ks[2 * i + 1], (n_modes, n, k) if kind == "dx" else (n_modes, k, n))
                if not in_step:  # cast and laid out once, outside the loop
                    a = jnp.swapaxes(a, 1, 2) if kind == "dw" else a
                    b = jnp.swapaxes(b, 1, 2) if kind == "dx" else b
                    a, b = a.astype(dtype), b.astype(dtype)
                ops.append((a, b, kind))

            def body(acc, _):
                cur = jax.lax.optimization_barrier(([(a, b) for a, b, _ in ops], acc))[0]  # keeps the work in the loop
                total = acc
                for (a, b), (_, _, kind) in zip(cur, ops):
                    if in_step:
                        a, b = a.astype(dtype), b.astype(dtype)
                        a = transposed(a) if kind == "dw" else a
                        b = transposed(b) if kind == "dx" else b
                    total = total + jnp.matmul(a, b, preferred_element_type=jnp.float32)[:, 0, 0].sum()
                return total, None

            return jax.lax.scan(body, jnp.float32(0), None, length=n_steps)[0]
        return devices.over_runs(jax.vmap(run))

    rkeys = prog.keys(list(range(prog.group)), seed=1)
    prod_s = median_seconds(lambda: product_loop(False)(rkeys), repeats)
    prod_in_s = median_seconds(lambda: product_loop(True)(rkeys), repeats)
    ms_ = lambda x: round(1e3 * x / n_steps, 3)
    flops = 2 * n_modes * sum(m * k * n for m, k, n, _ in shapes)
    return {
        "ms_per_step": {"step": ms_(step_s), "grad": ms_(grad_s), "products": ms_(prod_s), "products_in_step": ms_(prod_in_s)},
        "shares_ms": {"products": ms_(prod_s), "casts_and_copies": ms_(prod_in_s - prod_s),
                      "other_elementwise": ms_(grad_s - prod_in_s), "optimiser": ms_(step_s - grad_s)},
        "gflop_per_step": round(flops / 1e9, 3),
        "products_gflops_per_device": round(flops / (prod_s / n_steps) / 1e9, 1),
        "samples_per_s": round(prog.group * n_modes * cfg.batch_size * n_steps / step_s),
        "precision": cfg.precision, "devices": jax.device_count(), "platform": jax.default_backend(),
    }


def bench_metric(repeats: int = 7) -> float:
    """Milliseconds for one D_alpha on the 2401-state grid."""
    from mjx_space.explore import grid_positions

    _, p = grid_positions()
    h = jax.random.normal(jax.random.key(0), (p.shape[0], 3))
    return 1e3 * median_seconds(lambda: ms.dissimilarity(h, p, 0.0), repeats)


def timed(fn: Callable[[], object]) -> tuple[object, float]:
    """fn()'s result and its wall time in seconds."""
    t0 = time.perf_counter()
    out = jax.block_until_ready(fn())
    return out, time.perf_counter() - t0


def project(experiment: str = "paper", log=print) -> dict:
    """Each stage of one group of `experiment` measured at full size, and the whole sweep projected.

    Compiles and runs the sweep's own programs once (first call: compile + run) and again (run
    only): the data of one group, one epoch of its training, and its metric. The projection is
    compile + n_groups x (data + n_epochs x epoch + metric).
    """
    cfg = load_config(experiment)
    prog = program(cfg, group_size(cfg.runs_per_step))
    keys = prog.keys(list(range(prog.group)), seed=0)
    stages = {}
    data, first = timed(lambda: prog.data(keys))
    _, stages["data"] = timed(lambda: prog.data(keys))
    compile_s = first - stages["data"]
    log(f"data of one group: {stages['data']:.1f} s")
    state = prog.start(keys)
    chunk = prog.chunk(1)
    (state, _), first = timed(lambda: chunk((state, data)))
    (state, _), stages["epoch"] = timed(lambda: chunk((state, data)))
    compile_s += first - stages["epoch"]
    log(f"one epoch of one group: {stages['epoch']:.1f} s")
    _, first = timed(lambda: prog.evaluate(state.params))
    _, stages["metric"] = timed(lambda: prog.evaluate(state.params))
    compile_s += first - stages["metric"]
    n_groups = len(groups(cfg.n_runs, prog.group))
    samples = _epoch_samples(prog)
    per_group = stages["data"] + cfg.n_epochs * stages["epoch"] + stages["metric"]
    return {
        "experiment": experiment,
        "runs_per_group": prog.group,
        "groups": n_groups,
        "seconds": {"compile": round(compile_s, 2), **{k: round(v, 3) for k, v in stages.items()}},
        "train_samples_per_s": round(samples / stages["epoch"]),
        "projected_s": {
            "compile": round(compile_s, 1),
            "data": round(n_groups * stages["data"], 1),
            "train": round(n_groups * cfg.n_epochs * stages["epoch"], 1),
            "metric": round(n_groups * stages["metric"], 1),
            "total": round(compile_s + n_groups * per_group, 1),
        },
        "precision": cfg.precision,
        "devices": jax.device_count(),
        "platform": jax.default_backend(),
    }


def format_projection(p: dict) -> str:
    """The projection as a small table of stages."""
    total = p["projected_s"]["total"]
    lines = [f"projection of `{p['experiment']}`: {p['groups']} groups of {p['runs_per_group']} run(s) on "
             f"{p['devices']} {p['platform']} device(s); training in {p['precision']} at {p['train_samples_per_s']:,} samples/s",
             f"{'stage':10s} {'measured once':>14s} {'whole sweep':>12s} {'share':>6s}"]
    once = {"compile": p["seconds"]["compile"], "data": p["seconds"]["data"], "train": p["seconds"]["epoch"],
            "metric": p["seconds"]["metric"]}
    for k, v in p["projected_s"].items():
        if k != "total":
            unit = " /epoch" if k == "train" else (" /group" if k in ("data", "metric") else "")
            lines.append(f"{k:10s} {once[k]:>7.1f} s{unit:7s} {v / 60:>8.1f} min {100 * v / total:>5.0f}%")
    lines.append(f"{'total':10s} {'':>14s} {total / 60:>8.1f} min")
    return "\n".join(lines)


def run(repeats: int = 5) -> dict:
    """Every stage's figure, with the machine it was measured on (training at the default precision and in float32)."""
    return {
        "render_images_per_s": round(bench_render(repeats=repeats)),
        "kinematics_states_per_s": round(bench_kinematics(repeats=repeats)),
        "train_samples_per_s": round(bench_train(repeats=max(3, repeats // 2))),
        "train_samples_per_s_float32": round(bench_train("float32", repeats=max(3, repeats // 2))),
        "precision": Config().precision,
        "metric_ms_2401": round(bench_metric(repeats=repeats + 2), 2),
        "devices": jax.device_count(),
        "platform": jax.default_backend(),
        "repeats": repeats,
    }


def main(argv: list[str] | None = None) -> int:
    """Command line entry point."""
    parser = argparse.ArgumentParser(prog="python -m mjx_space.bench", description=__doc__)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--repeats", type=int, default=5, help="timed runs per stage (median)")
    parser.add_argument("--profile", action="store_true", help="instead: one training step taken apart (ms per step per device)")
    parser.add_argument("--project", metavar="EXPERIMENT",
                        help="instead: time one group of EXPERIMENT at full size and project the whole sweep")
    args = parser.parse_args(argv)
    if args.repeats < 1:
        parser.error("--repeats: expected a positive integer")
    use_cpu_cores()
    if args.profile:
        result = profile_step(repeats=args.repeats)
        print(json.dumps(result) if args.json else json.dumps(result, indent=1))
        return 0
    if args.project:
        try:
            result = project(args.project, log=(lambda *_: None) if args.json else print)
        except (ConfigError, ValueError) as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
        print(json.dumps(result) if args.json else format_projection(result))
        return 0
    result = run(args.repeats)
    if args.json:
        print(json.dumps(result))
    else:
        for k, v in result.items():
            print(f"{k:28s} {v:>14,}" if isinstance(v, int) else f"{k:28s} {v:>14}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
