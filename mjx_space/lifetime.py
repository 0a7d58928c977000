"""A world that changes during training (a config's `schedule:`): where its chunks end, the path of h through it, and
the measures of the switch each run records.

With a schedule the host loop trains each phase on its own world's data (made when the phase starts, the last phase's
dropped first), starts Adam over where a phase says so, and evaluates h on the grid at every chunk's end: its D0 and D10
go into the run's record (`path_epochs`, `path_D0`, `path_D10`), h itself into the checkpoints (`paths/run_N.npz`; run
0's beside the results as `path_run0.npz`). Chunks end at every phase's start and at each of the AFTER epochs after
the first switch, so that its transient is seen epoch by epoch.
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np

from mjx_space.config import Config
from mjx_space.metric import between

AFTER = 5  # the epochs after the first switch whose worst D0 is the transient
PATH_RUN0 = "path_run0.npz"
MEASURES = {
    "D0_after_switch": f"the worst (highest) D0 over the {AFTER} epochs after the first switch of worlds",
    "drift_D0": "D0 of h at the end against h at the first switch, after the affine fit, both ways averaged",
    "drift_D10": "the same with D10",
    "drift_procrustes": "the Procrustes disparity of h at the end and h at the first switch",
    "D0_at_switch": "D0 at the first switch (the end of the first world)",
}


class Segment(NamedTuple):
    """One phase as the loop runs it: its epochs, the config its data come from, the config whose optimiser trains it,
    and whether Adam starts over at its first epoch."""

    start: int
    end: int
    data: Config
    optimiser: Config
    restart: bool


def segments(cfg: Config) -> list[Segment]:
    """The schedule's phases (one phase of the config itself without a schedule). A phase trains with the optimiser of
    the last phase that started Adam over (the first phase's otherwise: the whole run's learning-rate schedule)."""
    phases = cfg.phases()
    out, owner = [], phases[0][1]
    for i, (start, phase_cfg, restart) in enumerate(phases):
        end = phases[i + 1][0] if i + 1 < len(phases) else cfg.n_epochs
        owner = phase_cfg if restart else owner
        out.append(Segment(start, end, phase_cfg, owner, restart))
    return out


def switch(cfg: Config) -> int | None:
    """The first epoch of the second phase (None without a schedule of two phases or more)."""
    return cfg.phases()[1][0] if len(cfg.schedule) > 1 else None


def chunk_ends(cfg: Config) -> list[int]:
    """The epochs at which chunks end: every chunk_epochs, every phase's start, and each of the AFTER epochs after the
    first switch."""
    ends = set(range(cfg.chunk_epochs, cfg.n_epochs, cfg.chunk_epochs)) | {cfg.n_epochs}
    if cfg.schedule:
        ends |= {s.start for s in segments(cfg) if s.start > 0}
        if (first := switch(cfg)) is not None:
            ends |= {e for e in range(first + 1, first + AFTER + 1) if e <= cfg.n_epochs}
    return sorted(ends)


def empty_path(cfg: Config, group: int, n_grid: int) -> dict[str, np.ndarray]:
    """The path's arrays for a checkpoint, NaN until evaluated: D0, D10 and h at every chunk's end, per run and mode."""
    n = len(chunk_ends(cfg))
    shape = (n, group, len(cfg.modes))
    return {
        "path_D0": np.full(shape, np.nan, np.float32),
        "path_D10": np.full(shape, np.nan, np.float32),
        "path_h": np.full(shape + (n_grid, cfg.dim_h), np.nan, np.float32),
    }


def measures(cfg: Config, path: dict[str, np.ndarray], i: int, j: int) -> dict:
    """Run i and mode j's record of the path: its epochs, D0 and D10 at each, and the measures of the first switch."""

    ends = chunk_ends(cfg)
    out = {
        "path_epochs": ends,
        "path_D0": [float(x) for x in path["path_D0"][:, i, j]],
        "path_D10": [float(x) for x in path["path_D10"][:, i, j]],
    }
    first = switch(cfg)
    if first is None:
        return out
    at = ends.index(first)
    after = [ends.index(e) for e in range(first + 1, first + AFTER + 1) if e in ends]
    drift = between(path["path_h"][at, i, j].astype(np.float64), path["path_h"][-1, i, j].astype(np.float64))
    return out | {
        "D0_at_switch": float(path["path_D0"][at, i, j]),
        "D0_after_switch": float(np.max(path["path_D0"][after, i, j])) if after else float("nan"),
        "drift_D0": drift["hdist_D0"],
        "drift_D10": drift["hdist_D10"],
        "drift_procrustes": drift["procrustes"],
    }


def path_file(root: Path, run: int) -> Path:
    """Where a finished run's path of h waits in the checkpoints."""
    return Path(root) / "paths" / f"run_{run}.npz"


def path_arrays(cfg: Config, path: dict[str, np.ndarray], i: int, grid_p: np.ndarray) -> dict[str, np.ndarray]:
    """Run i's path for its file: the chunks' end epochs, the first switch, p on the grid and h per mode at each end."""
    return {
        "epochs": np.asarray(chunk_ends(cfg)),
        "switch": np.asarray(switch(cfg) or -1),
        "p": np.asarray(grid_p),
        **{mode: path["path_h"][:, i, j] for j, mode in enumerate(cfg.modes)},
    }
