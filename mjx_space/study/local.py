"""A study's settings run as sweeps: in turn in this process, or a setting's groups of runs as tasks of their own
(the functions a Dask worker runs, `study.cluster`)."""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

from mjx_space import devices
from mjx_space.config import ConfigError
from mjx_space.loop import run_sweep
from mjx_space.plots import save_all
from mjx_space.results import load
from mjx_space.run import groups
from mjx_space.shape import RUNS_H, publish_runs
from mjx_space.study.registration import register
from mjx_space.study.spec import Study, get_study


def run_setting(
    file: str, name: str, label: str, folder: str, sharing: int = 1, progress: bool = False, worker: bool = True
) -> dict:
    """Run (or resume) one setting's sweep; returns its label, whether it ran, and its time (the task a Dask worker
    runs:
    worker=True sets up its devices, MJX_SPACE_CPU_DEVICES of them)."""
    if worker:
        devices.use_cpu_cores()
    study = get_study(name, file)
    sub = Path(folder) / label
    resume = (sub / "checkpoints" / "meta.json").exists() and not (sub / "results.json").exists()
    if (sub / "results.json").exists():
        finish_published(sub)
        return {"label": label, "ran": False, "seconds": 0.0}
    t0 = time.perf_counter()
    s = study.settings[label]
    run_sweep(
        study.config(label),
        sub,
        f"{name}/{label}",
        s.seed,
        resume,
        progress=progress,
        sharing=sharing,
        log=lambda line: print(f"{label}: {line}", file=sys.stderr, flush=True),
    )
    publish_runs(sub)
    return {
        "label": label,
        "ran": True,
        "resumed": resume,
        "seconds": round(time.perf_counter() - t0, 1),
        "pid": os.getpid(),
    }


def finish_published(sub: Path) -> bool:
    """A setting whose results.json was written but whose process died before the rest (the figures, then the runs
    published as RUNS_H): both done now from its checkpoints' embeddings; whether there was anything to finish."""
    if (sub / RUNS_H).exists() or not (sub / "checkpoints" / "embeddings").is_dir():
        return False
    save_all(sub, *load(sub))
    publish_runs(sub)
    return True


def setting_groups(file: str, name: str, label: str) -> int:
    """How many groups of runs a setting's sweep has on a worker (its devices decide the grouping)."""
    devices.use_cpu_cores()
    cfg = get_study(name, file).config(label)
    try:
        return len(groups(cfg.n_runs, devices.group_size(cfg.runs_per_step)))
    except ValueError as e:
        raise ConfigError(str(e)) from None


def run_group(file: str, name: str, label: str, folder: str, group: int, sharing: int = 1) -> dict:
    """Train one group of a setting's runs (a Dask task): its checkpoints and records in the setting's folder, nothing
    else."""
    devices.use_cpu_cores()
    sub = Path(folder) / label
    if (sub / "results.json").exists():
        return {"label": label, "group": group, "ran": False, "seconds": 0.0}
    study = get_study(name, file)
    t0 = time.perf_counter()
    run_sweep(
        study.config(label),
        sub,
        f"{name}/{label}",
        study.settings[label].seed,
        resume=True,
        progress=False,
        sharing=sharing,
        only=(group,),
        log=lambda line: print(f"{label}: {line}", file=sys.stderr, flush=True),
    )
    return {
        "label": label,
        "group": group,
        "ran": True,
        "seconds": round(time.perf_counter() - t0, 1),
        "pid": os.getpid(),
    }


def finish_setting(file: str, name: str, label: str, folder: str, sharing: int, *parts: dict) -> dict:
    """A setting whose groups have all been trained: its results, figures and published runs (a Dask task after its
    groups)."""
    out = run_setting(file, name, label, folder, sharing, False)
    return out | {
        "ran": out["ran"] or any(p["ran"] for p in parts),
        "seconds": round(sum(p["seconds"] for p in parts) + out["seconds"], 1),
    }


def run_local(study: Study, folder: Path, labels: list[str], progress: bool) -> list[dict]:
    """Each setting in turn in this process, the claims registered first and each setting's start when it starts."""
    register(study, folder)
    out = []
    for i, label in enumerate(labels):
        register(study, folder, [label])
        print(f"[{i + 1}/{len(labels)}] {label}: running into {folder / label}", file=sys.stderr, flush=True)
        out.append(run_setting(str(study.file), study.name, label, str(folder), 1, progress, worker=False))
        print(f"[{i + 1}/{len(labels)}] {label}: done in {out[-1]['seconds']:.0f} s", file=sys.stderr, flush=True)
    return out
