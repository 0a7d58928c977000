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


def bench_train(precision: str = "float32", n_transitions: int = 12_800, repeats: int = 3) -> float:
    """Training samples/s, aggregated over the runs (one per device) and modes trained together.

    Uses the sweep's own compiled program on real exploration data; one epoch per timed call.
    """
    from mjx_space.config import make_config
    from mjx_space.sweep import program

    cfg = make_config({"n_rooms": 1, "n_transitions": n_transitions, "precision": precision})
    prog = program(cfg, jax.device_count())
    keys = prog.keys(list(range(prog.group)), seed=0)
    data = jax.block_until_ready(prog.data(keys))
    state = prog.init(keys)
    chunk = prog.chunk(1)
    samples = prog.group * len(cfg.modes) * prog.train.steps_per_epoch * cfg.batch_size
    return samples / median_seconds(lambda: chunk((state, data)), repeats)


def bench_metric(repeats: int = 7) -> float:
    """Milliseconds for one D_alpha on the 2401-state grid."""
    from mjx_space.explore import grid_positions

    _, p = grid_positions()
    h = jax.random.normal(jax.random.key(0), (p.shape[0], 3))
    return 1e3 * median_seconds(lambda: ms.dissimilarity(h, p, 0.0), repeats)


def run(repeats: int = 5) -> dict:
    """Every stage's figure, with the machine it was measured on."""
    return {
        "render_images_per_s": round(bench_render(repeats=repeats)),
        "kinematics_states_per_s": round(bench_kinematics(repeats=repeats)),
        "train_samples_per_s": round(bench_train(repeats=max(3, repeats // 2))),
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
    args = parser.parse_args(argv)
    if args.repeats < 1:
        parser.error("--repeats: expected a positive integer")
    result = run(args.repeats)
    if args.json:
        print(json.dumps(result))
    else:
        for k, v in result.items():
            print(f"{k:28s} {v:>14,}" if isinstance(v, int) else f"{k:28s} {v:>14}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
