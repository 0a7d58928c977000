"""Runs compiled for the devices: `make_train`'s pure functions vmapped over modes and runs, sharded over devices.

A group of runs (one per device by default) is generated, initialised and trained in chunks of
epochs; the host loop (`mjx_space.loop`) and the bench use these programs, and `experiment(key)`
of `make_train` is the same computation in one piece (a test checks they agree).
"""

from __future__ import annotations

import functools
from typing import Any, NamedTuple

import jax
import numpy as np

from mjx_space import devices
from mjx_space.builtin_worlds import world
from mjx_space.config import Config
from mjx_space.explore import Exploration
from mjx_space.train import make_evaluate_sample, make_train, reads_sensations


def run_key(seed: int, run: int) -> jax.Array:
    """The key of run `run`: independent of how runs are grouped, so results don't depend on devices."""
    return jax.random.fold_in(jax.random.PRNGKey(seed), run)


class Group(NamedTuple):
    """The runs trained together: `runs` fills every device, its first `real` are the group's own (the rest are
    padding)."""

    runs: list[int]
    real: int


def groups(n_runs: int, group: int) -> list[Group]:
    """Runs per group; the last group is padded with copies of its last run, which are not real."""
    out = []
    for i in range(0, n_runs, group):
        own = list(range(i, min(i + group, n_runs)))
        out.append(Group(own + [own[-1]] * (group - len(own)), len(own)))
    return out


class Program:
    """The compiled pieces of one configuration for groups of `group` runs, split over the devices."""

    def __init__(self, cfg: Config, group: int):
        self.cfg, self.group = cfg, group
        self.train = t = make_train(cfg)
        # A world whose rooms cannot be batched (the camera branching on each object's kind when objects are
        # drawn with replacement) says so: a device's runs are then made one after the other.
        sequential = not world(cfg.world).batched(Exploration.of(cfg))
        self.data = devices.over_runs(lambda keys: jax.lax.map(t.data, keys) if sequential else jax.vmap(t.data)(keys))
        self.heldout = devices.over_runs(
            lambda keys: jax.lax.map(t.heldout, keys) if sequential else jax.vmap(t.heldout)(keys)
        )
        self.heldout_loss = devices.over_runs(lambda pd: jax.vmap(jax.vmap(t.heldout_loss))(*pd))
        self.start = devices.over_runs(jax.vmap(t.start))
        # The metric runs on one device: its LAPACK calls (lstsq, SVD) from two device threads at
        # once were seen to deadlock on CPU. It is a small part of the time.
        # It runs per run, so that a run's numbers do not depend on how many runs share its group.
        self._evaluate = jax.jit(jax.vmap(t.evaluate, in_axes=(0, None)))
        self._sample = jax.jit(jax.vmap(make_evaluate_sample(cfg), in_axes=(0, None)))
        self._views = jax.jit(t.views) if reads_sensations(cfg) else None
        self._chunks: dict[int, Any] = {}
        self._restart = None

    def chunk(self, n_epochs: int):
        """The compiled program for n_epochs more epochs of every (run, mode) of a group: (state, data) -> (state,
        losses)."""
        if n_epochs not in self._chunks:
            f = jax.vmap(jax.vmap(lambda s, d: self.train.chunk(s, d, n_epochs)))
            self._chunks[n_epochs] = devices.over_runs(lambda sd: f(*sd))
        return self._chunks[n_epochs]

    def restart(self, state):
        """The group's states with Adam started over (its moments and its step count: the learning-rate schedule
        restarts)."""
        if self._restart is None:
            tx = self.train.parts.optimizer
            f = jax.vmap(jax.vmap(lambda s: s.replace(opt_state=tx.init(s.params))))
            self._restart = devices.over_runs(f)
        return self._restart(state)

    def evaluate_grid(self, params) -> dict[str, np.ndarray]:
        """D0, D10 and h on the grid of every (run, mode) of a group (the path of h through a schedule), on the host."""
        params = devices.on_first_device(params)
        keep = ("D0", "D10", "h")
        per_run = [
            {
                k: v
                for k, v in devices.to_host(self._evaluate(jax.tree.map(lambda x: x[i], params), None)).items()
                if k in keep
            }
            for i in range(self.group)
        ]
        return jax.tree.map(lambda *runs: np.stack(runs), *per_run)

    def evaluate(self, params, keys: jax.Array | None = None) -> dict[str, np.ndarray]:
        """Metrics of every (run, mode) of a group, one run at a time on this process's first device, on the host; an
        objective that reads h from sensations needs the runs' keys (its views of their rooms)."""
        if self._views is not None and keys is None:
            raise ValueError(f"objective {self.cfg.objective!r} reads h from sensations: evaluate needs the runs' keys")
        params = devices.on_first_device(params)
        one = lambda i: jax.tree.map(lambda x: x[i], params)  # noqa: E731
        keys = None if self._views is None else devices.on_first_device(keys)
        per_run = []
        for i in range(self.group):
            seen = None if keys is None else self._views(keys[i])
            per_run.append(devices.to_host(self._evaluate(one(i), seen)) | devices.to_host(self._sample(one(i), seen)))
        return jax.tree.map(lambda *runs: np.stack(runs), *per_run)

    def keys(self, runs: list[int], seed: int) -> jax.Array:
        """The runs' keys, laid out over the devices of every process."""
        return devices.put_runs(np.stack([np.asarray(run_key(seed, r)) for r in runs]))


@functools.lru_cache(maxsize=4)
def program(cfg: Config, group: int) -> Program:
    """The Program of (cfg, group), compiled once while it is among the four most recent (a schedule's phases, a study's
    settings)."""
    return Program(cfg, group)
