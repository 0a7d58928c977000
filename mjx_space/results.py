"""A sweep's files: results.json, results.csv, the run-0 embedding; written atomically, read back for figures.

Nothing here needs JAX: the figures (`mjx_space.plots`) are functions of these files alone.
"""

from __future__ import annotations

import csv
import io
import json
import platform
from importlib import metadata
from pathlib import Path

import numpy as np

from mjx_space.files import atomic_write, npz_bytes

METRICS = ("D0", "D10")
POSE_METRICS = ("D0_pose", "D10_pose")  # with a turning camera: against the configuration (x, y, r cos yaw, r sin yaw)
SHARES = ("r2_position", "r2_pose")  # with a turning camera: h's variance linear in the position, in the configuration
EMBEDDING = "embedding_run0.npz"


def versions() -> dict[str, str]:
    """Versions of Python and the packages that produce the numbers."""
    out = {"python": platform.python_version()}
    for pkg in ("jax", "jaxlib", "mujoco", "mujoco-mjx", "flax", "optax", "orbax-checkpoint", "numpy", "mjx_space"):
        try:
            out[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            pass
    return out


def run_records(runs: list[int], modes: tuple[str, ...], metrics: dict, curves: np.ndarray) -> list[dict]:
    """One record per (run, mode) of a trained group: D0, D10, losses, profile and spectra."""
    out = []
    for i, run in enumerate(runs):
        for j, mode in enumerate(modes):
            rec = {"run": run, "mode": mode, "D0": float(metrics["D0"][i, j]), "D10": float(metrics["D10"][i, j]),
                   "final_loss": float(curves[i, j, -1]), "losses": [float(x) for x in curves[i, j]]}
            rec |= {key: float(metrics[key][i, j]) for key in POSE_METRICS + SHARES if key in metrics}
            for key in ("profile", "sv_h", "sv_w_t", "sv_w_tp1", "profile_pose"):
                if key in metrics:
                    rec[key] = [float(x) for x in metrics[key][i, j]]
            out.append(rec)
    return out


def embedding_arrays(modes: tuple[str, ...], metrics: dict, i: int) -> dict[str, np.ndarray]:
    """What the figures need of run i: h per mode (key: the mode), its projected positions (q_MODE), the grid's m and p (and yaw)."""
    out = {mode: np.asarray(metrics["h"][i, j]) for j, mode in enumerate(modes)}
    out |= {f"q_{mode}": np.asarray(metrics["q"][i, j]) for j, mode in enumerate(modes)}
    out["m"], out["p"] = np.asarray(metrics["grid_m"][i, 0]), np.asarray(metrics["grid_p"][i, 0])
    if "grid_yaw" in metrics:
        out["yaw"] = np.asarray(metrics["grid_yaw"][i, 0])
    return out


def summarise(runs: list[dict], modes: tuple[str, ...]) -> dict:
    """Median and quartiles per mode and measure."""
    out = {}
    for mode in modes:
        out[mode] = {}
        for key in METRICS + tuple(k for k in POSE_METRICS if runs and k in runs[0]) + ("final_loss",):
            v = np.array([r[key] for r in runs if r["mode"] == mode], float)
            out[mode][key] = {"median": float(np.median(v)), "q25": float(np.quantile(v, 0.25)),
                              "q75": float(np.quantile(v, 0.75)), "n": int(v.size)}
    return out


def format_summary(results: dict) -> str:
    """A small table of medians and quartiles per mode."""
    lines = [f"{'mode':8s} {'D0 median [q25, q75]':>28s} {'D10 median [q25, q75]':>28s}"]
    for mode, s in results["summary"].items():
        cell = lambda k: f"{s[k]['median']:.4f} [{s[k]['q25']:.4f}, {s[k]['q75']:.4f}]"
        lines.append(f"{mode:8s} {cell('D0'):>28s} {cell('D10'):>28s}")
        if "D0_pose" in s:
            lines.append(f"{'  pose':8s} {cell('D0_pose'):>28s} {cell('D10_pose'):>28s}")
    return "\n".join(lines)


def csv_text(results: dict) -> str:
    """results.csv: one row per (run, mode)."""
    buf = io.StringIO()
    w = csv.writer(buf)
    pose = [k for k in POSE_METRICS if results["runs"] and k in results["runs"][0]]
    w.writerow(["run", "mode", "D0", "D10", "final_loss"] + pose)
    for r in results["runs"]:
        w.writerow([r["run"], r["mode"], f"{r['D0']:.6f}", f"{r['D10']:.6f}", f"{r['final_loss']:.6f}"] + [f"{r[k]:.6f}" for k in pose])
    return buf.getvalue()


def write_outputs(out: Path, results: dict, embedding: dict) -> list[Path]:
    """results.json, results.csv and the run-0 embedding, each written atomically."""
    written = [atomic_write(out / "results.json", json.dumps(results, indent=1)),
               atomic_write(out / "results.csv", csv_text(results))]
    if embedding:
        written.append(atomic_write(out / EMBEDDING, npz_bytes(embedding)))
    return written


def load(folder: Path | str) -> tuple[dict, dict[str, np.ndarray]]:
    """A sweep's results.json and run-0 embedding ({} if it has none), as written by `write_outputs`."""
    folder = Path(folder)
    results = json.loads((folder / "results.json").read_text())
    return results, load_embedding(folder / EMBEDDING)


def load_embedding(path: Path | str) -> dict[str, np.ndarray]:
    """The arrays of an embedding file ({} if there is none)."""
    path = Path(path)
    if not path.exists():
        return {}
    with np.load(path) as z:
        return {k: z[k] for k in z.files}
