"""Which precision trains faster here: both precisions' epochs of one group, alternated in one process.

    python scripts/precision_speed.py [--at paper] [--epochs 6]

One group of the experiment at its full size (one run per device, the sweep's own compiled chunk),
the same data for both precisions; after one epoch each (which compiles), the epochs alternate
(bfloat16 first, then float32 first, ...), each precision training on from its own state, so the
machine's drift falls on both alike. Prints one JSON line per precision: the epochs' seconds, their
median and samples/s; and the count of subnormal floats in Adam's state at the end (a float32
slowdown this would explain; none has been seen). `devices.precision_for("auto")` follows these.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import jax
import numpy as np

from mjx_space import devices
from mjx_space.config import PRECISIONS


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--at", default="paper", help="the experiment whose sizes are timed (default: paper)")
    parser.add_argument("--epochs", type=int, default=6, help="timed epochs per precision (default 6)")
    args = parser.parse_args()
    devices.use_cpu_cores()
    from mjx_space.bench import training_group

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


if __name__ == "__main__":
    sys.exit(main())
