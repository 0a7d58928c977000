"""What a smoke run is made of before training, for the regression test: `fingerprint(cfg)`, and its comparison.

The motor draws, hops, rooms and evaluation grid are integer PRNG draws turned into floats by exact
or elementwise arithmetic; the positions, pixels and first loss go through trigonometry, ray casting
and products. `python tests/fingerprint.py OUT.npz [--set KEY=VALUE ...]` records one (the CPU's model goes
into the file); `compare` says how far two are apart, and `--against FILE` prints that instead of recording.

On one CPU, `XLA_FLAGS=--xla_cpu_max_isa=AVX python tests/fingerprint.py x --against FILE` shows what a
change of arithmetic (no FMA) moves; it measured the tolerances of tests/test_sweep.py on the EPYC. Whether
`--xla_cpu_max_isa=AVX2` on an AVX-512 Xeon reproduces the EPYC's numbers is untested (it needs the Xeon:
this command against tests/data/fingerprint_smoke_seed0.epyc_zen3.npz, and a smoke sweep against
tests/data/smoke_seed0*.epyc_zen3.json); no test relies on it.
"""

from __future__ import annotations

import argparse
import json
import sys

import jax
import numpy as np

EXACT = (
    "m_t",
    "m_tp1",
    "base_t",
    "base_tp1",
    "room_centre",
    "room_yaw",
    "room_colour",
    "room_floor",
    "room_wall",
    "grid_m",
    "params",
)
CLOSE = ("p_t", "p_tp1", "grid_p")  # metres
PIXELS = ("s_t", "s_tp1")  # uint8
PARAM_STRIDE, N_IMAGES = 37, 32  # a sample of the initial weights, of the images per mode: tests/data stays small


def fingerprint(cfg, seed: int = 0, run: int = 0) -> dict[str, np.ndarray]:
    """Run `run`'s data, initial parameters and first-batch loss under cfg, as flat numpy arrays."""
    from mjx_space.explore import explore_program, grid_positions
    from mjx_space.run import run_key
    from mjx_space.train import make_train

    t = make_train(cfg)
    key = run_key(seed, run)
    rooms, data = jax.jit(lambda k: explore_program(jax.random.fold_in(k, 0), _exploration(cfg)))(key)
    state = jax.jit(t.start)(key)
    first = jax.tree.map(lambda x: x[0], state)
    idx = t.parts.batches(first)[0]
    one_mode = jax.tree.map(lambda x: x[0], data)
    loss = jax.jit(t.parts.loss)(first.params, *t.parts.batch(one_mode, idx, None))
    grid_m, grid_p = grid_positions(cfg.grid_n)
    leaves = jax.tree.leaves(first.params)
    out = {
        "m_t": data.m_t,
        "m_tp1": data.m_tp1,
        "base_t": data.base_t,
        "base_tp1": data.base_tp1,
        "p_t": data.p_t,
        "p_tp1": data.p_tp1,
        "s_t": data.s_t,
        "s_tp1": data.s_tp1,
        "room_centre": rooms.centre,
        "room_yaw": rooms.yaw,
        "room_colour": rooms.colour,
        "room_floor": rooms.floor_colours,
        "room_wall": rooms.wall_colours,
        "grid_m": grid_m,
        "grid_p": grid_p,
        "params": np.concatenate([np.ravel(x) for x in leaves])[::PARAM_STRIDE],
        "first_loss": loss,
    }
    out = {k: np.asarray(v) for k, v in out.items()}
    for k in PIXELS:
        out[k] = out[k][:, :N_IMAGES]
    return out


def _exploration(cfg):
    from mjx_space.explore import Exploration

    return Exploration.of(cfg)


def compare(a: dict, b: dict) -> dict[str, float]:
    """How far fingerprint b is from a: exact keys' count of differing values, the largest |difference| of the
    close ones (metres), the share of pixels that differ and their largest difference (of 255), the first loss's
    relative difference."""
    out = {}
    for k in EXACT:
        out[k] = int(np.sum(np.asarray(a[k]) != np.asarray(b[k])))
    for k in CLOSE:
        out[k] = float(np.max(np.abs(np.asarray(a[k], np.float64) - np.asarray(b[k], np.float64))))
    for k in PIXELS:
        d = np.abs(np.asarray(a[k], np.int16) - np.asarray(b[k], np.int16))
        out[f"{k}_share"] = float(np.mean(d > 0))
        out[f"{k}_max"] = int(d.max())
    out["first_loss"] = float(abs(b["first_loss"] / a["first_loss"] - 1))
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("out", help="the .npz to write (or, with --against, to compare)")
    parser.add_argument("--experiment", default="smoke")
    parser.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE")
    parser.add_argument("--against", help="instead of recording: compare this run with the recorded FILE")
    args = parser.parse_args(argv)
    from mjx_space.devices import cpu_info, use_cpu_cores
    from mjx_space.experiments import load_config, parse_set

    use_cpu_cores()
    cfg = load_config(args.experiment, overrides=parse_set(args.set))
    got = fingerprint(cfg)
    if args.against:
        print(json.dumps(compare(dict(np.load(args.against)), got)))
        return 0
    np.savez_compressed(args.out, cpu=cpu_info()["model"], config=json.dumps(cfg.to_dict()), **got)
    return 0


if __name__ == "__main__":
    sys.exit(main())
