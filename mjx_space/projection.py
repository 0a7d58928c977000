"""What a sweep will cost here: one group of a config's runs timed at full size, the whole sweep projected.

The sweep's own programs are compiled and run once (compile + run) and again (run only): the data of one group, one
epoch of its training and its metric. The projection is compile + n_groups x (data + n_epochs x epoch + metric); the
bench prints it for an experiment (`python -m mjx_space.bench --project NAME`), a study's `--check --project` for each
of its settings.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import jax

from mjx_space import devices
from mjx_space.config import Config
from mjx_space.run import groups, program


def timed(fn: Callable[[], object]) -> tuple[object, float]:
    """fn()'s result and its wall time in seconds."""
    t0 = time.perf_counter()
    out = jax.block_until_ready(fn())
    return out, time.perf_counter() - t0


def epoch_samples(prog) -> int:
    """Training samples in one epoch of a group: runs x modes x steps x batch."""
    return prog.group * len(prog.cfg.modes) * prog.train.steps_per_epoch * prog.cfg.batch_size


def project(cfg: Config, log: Callable[[str], None] = print) -> dict:
    """Each stage of one group of cfg's runs measured at full size, and the whole sweep projected (seconds)."""
    prog = program(cfg, devices.group_size(cfg.runs_per_step))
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
    _, first = timed(lambda: prog.evaluate(state.params, keys))
    _, stages["metric"] = timed(lambda: prog.evaluate(state.params, keys))
    compile_s += first - stages["metric"]
    n_groups = len(groups(cfg.n_runs, prog.group))
    per_group = stages["data"] + cfg.n_epochs * stages["epoch"] + stages["metric"]
    return {
        "runs_per_group": prog.group,
        "groups": n_groups,
        "seconds": {"compile": round(compile_s, 2), **{k: round(v, 3) for k, v in stages.items()}},
        "train_samples_per_s": round(epoch_samples(prog) / stages["epoch"]),
        "projected_s": {
            "compile": round(compile_s, 1),
            "data": round(n_groups * stages["data"], 1),
            "train": round(n_groups * cfg.n_epochs * stages["epoch"], 1),
            "metric": round(n_groups * stages["metric"], 1),
            "total": round(compile_s + n_groups * per_group, 1),
        },
        "precision": devices.precision_for(cfg.precision),
    }
