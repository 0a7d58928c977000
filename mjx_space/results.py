"""A sweep's files: results.json, results.csv, the embeddings of run 0 and of each mode's median run; written
atomically, read back for figures.

Nothing here needs JAX: the figures (`mjx_space.plots`) are functions of these files alone.
"""

from __future__ import annotations

import csv
import datetime
import io
import json
import math
import platform
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

from mjx_space.files import atomic_write, npz_bytes
from mjx_space.stats import claim_tests, format_tests

METRICS = ("D0", "D10")
HELDOUT = "heldout_loss"  # with n_heldout: the run's loss on transitions of its rooms it never trained on
POSE_METRICS = ("D0_pose", "D10_pose")  # with a turning camera: against the configuration (x, y, r cos yaw, r sin yaw)
SHARES = ("r2_position", "r2_pose")  # with a turning camera: h's variance linear in the position, in the configuration
EMBEDDING = "embedding_run0.npz"
MEDIAN = "embedding_median.npz"  # each mode's median run by D0: what Figure 2b draws
FLAT = 0.1  # h is flat when its third centred singular value is under FLAT x its second
DIM_SHARE = 0.1  # a dimension counts when its centred singular value is over DIM_SHARE x the first
DIMS = (
    "dim_h_count",
    "dim_h_pr",
    "dim_p_count",
    "dim_p_pr",
    "dim_jac_count",
    "dim_jac_pr",
)  # per run: h's, p's, dh/dm's


def versions() -> dict[str, str]:
    """Versions of Python and the packages that produce the numbers."""
    out = {"python": platform.python_version()}
    for pkg in ("jax", "jaxlib", "mujoco", "mujoco-mjx", "flax", "optax", "orbax-checkpoint", "numpy", "mjx_space"):
        try:
            out[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            pass
    return out


def strict(x: Any) -> Any:
    """x with every NaN or infinite float as None (null: strict JSON has neither)."""
    if isinstance(x, dict):
        return {k: strict(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [strict(v) for v in x]
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def non_finite(runs: list[dict]) -> list[str]:
    """'NAME (run R, MODE)' for each recorded number of the runs that is NaN or infinite (written as null)."""
    return [
        f"{k} (run {r['run']}, {r['mode']})"
        for r in runs
        for k, v in r.items()
        if isinstance(v, float) and not math.isfinite(v)
    ]


def run_records(runs: list[int], modes: tuple[str, ...], metrics: dict, curves: np.ndarray) -> list[dict]:
    """One record per (run, mode) of a trained group: D0, D10, losses, profile and spectra."""
    out = []
    for i, run in enumerate(runs):
        for j, mode in enumerate(modes):
            rec = {
                "run": run,
                "mode": mode,
                "D0": float(metrics["D0"][i, j]),
                "D10": float(metrics["D10"][i, j]),
                "final_loss": float(curves[i, j, -1]),
                "losses": [float(x) for x in curves[i, j]],
            }
            rec |= {key: float(metrics[key][i, j]) for key in POSE_METRICS + SHARES if key in metrics}
            rec |= {key: float(v[i, j]) for key, v in metrics.get("measures", {}).items()}
            for key in ("profile", "sv_h", "sv_p", "sv_jac", "sv_w_t", "sv_w_tp1", "profile_pose"):
                if key in metrics:
                    rec[key] = [float(x) for x in metrics[key][i, j]]
            out.append(rec | dimensions(rec))
    return out


def embedding_arrays(modes: tuple[str, ...], metrics: dict, i: int) -> dict[str, np.ndarray]:
    """What the figures need of a group's run i: h per mode (key: the mode), its projected positions (q_MODE), the
    grid's m and p (and yaw)."""
    out = {mode: np.asarray(metrics["h"][i, j]) for j, mode in enumerate(modes)}
    out |= {f"q_{mode}": np.asarray(metrics["q"][i, j]) for j, mode in enumerate(modes)}
    out["m"], out["p"] = np.asarray(metrics["grid_m"][i, 0]), np.asarray(metrics["grid_p"][i, 0])
    if "grid_yaw" in metrics:
        out["yaw"] = np.asarray(metrics["grid_yaw"][i, 0])
    if "sample_h" in metrics:  # the motor sample (sample_m, sample_p) and h on it per mode (sample_MODE)
        out |= {f"sample_{mode}": np.asarray(metrics["sample_h"][i, j]) for j, mode in enumerate(modes)}
        out["sample_m"], out["sample_p"] = np.asarray(metrics["sample_m"][i, 0]), np.asarray(metrics["sample_p"][i, 0])
    return out


def median_runs(runs: list[dict], modes: tuple[str, ...]) -> dict[str, int]:
    """Each mode's median run by D0 (of an even count, the lower of the two middle runs; ties by run index)."""
    out = {}
    for mode in modes:
        ranked = sorted((r["D0"], r["run"]) for r in runs if r["mode"] == mode)
        if ranked:
            out[mode] = ranked[(len(ranked) - 1) // 2][1]
    return out


def median_embedding(per_run: dict[int, dict[str, np.ndarray]], chosen: dict[str, int]) -> dict[str, np.ndarray]:
    """One embedding file of each mode's chosen run: h and q per mode from that run, run_MODE its index, the grid's m, p
    (and yaw)."""
    first = per_run[next(iter(chosen.values()))]
    out = {k: first[k] for k in ("m", "p", "yaw") if k in first}
    for mode, run in chosen.items():
        out[mode], out[f"q_{mode}"] = per_run[run][mode], per_run[run][f"q_{mode}"]
        out[f"run_{mode}"] = np.asarray(run)
    return out


def dimension_count(sv: list[float] | np.ndarray, share: float = DIM_SHARE) -> int:
    """How many centred singular values are over `share` x the first: the dimensions an embedding visibly spans."""
    sv = np.asarray(sv, float)
    return int(np.sum(sv > share * sv[0])) if sv.size and sv[0] > 0 else 0


def participation_ratio(sv: list[float] | np.ndarray) -> float:
    """(sum of variances)^2 / sum of squared variances, variances = sv^2: 1 for a line, d for d equal directions."""
    var = np.asarray(sv, float) ** 2
    return float(var.sum() ** 2 / np.sum(var**2)) if var.sum() > 0 else 0.0


def dimensions(rec: dict) -> dict:
    """A run's estimated dimensions of h, p and dh/dm from their singular values (`sv_h`, `sv_p`, `sv_jac`, the
    Jacobian's averaged over the motor sample): the count and the participation ratio."""
    out = {}
    for name in ("h", "p", "jac"):
        if f"sv_{name}" in rec:
            out[f"dim_{name}_count"] = dimension_count(rec[f"sv_{name}"])
            out[f"dim_{name}_pr"] = participation_ratio(rec[f"sv_{name}"])
    return out


def is_flat(sv: list[float] | np.ndarray) -> bool:
    """Whether h is flat: its third centred singular value under FLAT x its second (True for h of 2 dimensions)."""
    return len(sv) < 3 or bool(sv[2] < FLAT * sv[1])


def measure_keys(runs: list[dict]) -> tuple[str, ...]:
    """The numbers of plugin measures in a sweep's records: every scalar a record has beyond the built-in ones."""
    built_in = set(METRICS + POSE_METRICS + SHARES + DIMS) | {"run", "mode", "final_loss"}
    return tuple(k for k, v in (runs[0] if runs else {}).items() if k not in built_in and isinstance(v, float))


def summarise(runs: list[dict], modes: tuple[str, ...]) -> dict:
    """Median and quartiles per mode and measure."""
    out = {}
    for mode in modes:
        out[mode] = {}
        for key in (
            METRICS
            + tuple(k for k in POSE_METRICS + DIMS if runs and k in runs[0])
            + measure_keys(runs)
            + ("final_loss",)
        ):
            v = np.array([r[key] for r in runs if r["mode"] == mode], float)
            out[mode][key] = {
                "median": float(np.median(v)),
                "q25": float(np.quantile(v, 0.25)),
                "q75": float(np.quantile(v, 0.75)),
                "n": int(v.size),
            }
    return out


def format_summary(results: dict) -> str:
    """A small table of medians and quartiles per mode (the first column as wide as the longest mode's name)."""
    w = max([8] + [len(mode) for mode in results["summary"]])
    lines = [f"{'mode':{w}s} {'D0 median [q25, q75]':>28s} {'D10 median [q25, q75]':>28s}"]
    for mode, s in results["summary"].items():
        cell = lambda k: f"{s[k]['median']:.4f} [{s[k]['q25']:.4f}, {s[k]['q75']:.4f}]"
        lines.append(f"{mode:{w}s} {cell('D0'):>28s} {cell('D10'):>28s}")
        if "D0_pose" in s:
            lines.append(f"{'  pose':{w}s} {cell('D0_pose'):>28s} {cell('D10_pose'):>28s}")
    extra = measure_keys(results["runs"])
    for key in extra:
        lines.append(
            f"{key:28s} " + "  ".join(f"{mode} {s[key]['median']:.4g}" for mode, s in results["summary"].items())
        )
    first = next(iter(results["summary"].values()), {})
    if "dim_h_pr" in first:
        lines.append(f"{'mode':{w}s} {'dim h: count, PR':>28s} {'dim p: count, PR':>28s}  (medians)")
        for mode, s in results["summary"].items():
            dims = lambda x: f"{s[f'dim_{x}_count']['median']:.0f}, {s[f'dim_{x}_pr']['median']:.2f}"
            lines.append(f"{mode:{w}s} {dims('h'):>28s} {dims('p'):>28s}")
    return "\n".join(lines)


def csv_text(results: dict) -> str:
    """results.csv: one row per (run, mode)."""
    buf = io.StringIO()
    w = csv.writer(buf)
    pose = [k for k in POSE_METRICS + DIMS if results["runs"] and k in results["runs"][0]] + list(
        measure_keys(results["runs"])
    )
    w.writerow(["run", "mode", "D0", "D10", "final_loss"] + pose)
    for r in results["runs"]:
        w.writerow(
            [r["run"], r["mode"], f"{r['D0']:.6f}", f"{r['D10']:.6f}", f"{r['final_loss']:.6f}"]
            + [f"{r[k]:.6f}" if isinstance(r[k], float) else str(r[k]) for k in pose]
        )
    return buf.getvalue()


def write_outputs(out: Path, results: dict, embeddings: dict[str, dict]) -> list[Path]:
    """results.json, results.csv and the embedding files ({file name: arrays}), each written atomically."""
    written = [
        atomic_write(out / "results.json", json.dumps(strict(results), indent=1, allow_nan=False)),
        atomic_write(out / "results.csv", csv_text(results)),
    ]
    for name, arrays in embeddings.items():
        if arrays:
            written.append(atomic_write(out / name, npz_bytes(arrays)))
    return written


def rederive(folder: Path | str, today: str | None = None) -> tuple[dict, bool]:
    """A finished sweep's claims tested again with today's `stats.claim_tests` on its recorded runs; where they differ
    from the recorded `tests`, results.json gets the new ones, and `tests_rederived` the date and the tests they replace
    (appended to any earlier re-derivation), and sweep.log a dated section with the new table. Returns the results and
    whether anything changed. Nothing is retrained: the runs' numbers are the recorded ones."""

    folder = Path(folder)
    path = folder / "results.json"
    if not path.is_file():
        raise FileNotFoundError(f"{folder}: no results.json (a finished sweep's folder is needed)")
    results = json.loads(path.read_text())
    fresh = claim_tests(results["runs"])
    if strict(fresh) == strict(results.get("tests")):
        return results, False
    today = today or datetime.date.today().isoformat()
    history = list(results.get("tests_rederived", []))
    history.append(
        {
            "date": today,
            "by": "python -m mjx_space.sweep --report-only (stats.claim_tests on the recorded runs)",
            "replaced": results.get("tests", []),
        }
    )
    results["tests"], results["tests_rederived"] = fresh, history
    atomic_write(path, json.dumps(strict(results), indent=1, allow_nan=False))
    log = folder / "sweep.log"
    if log.is_file():
        atomic_write(
            log,
            log.read_text().rstrip("\n") + f"\n\n# re-derived on {today} by python -m mjx_space.sweep "
            "--report-only: the recorded runs, tested with that day's claims (the lines above are the sweep's own)\n"
            "paired Wilcoxon signed-rank tests of the paper's claims:\n" + format_tests(fresh) + "\n",
        )
    return results, True


def load(folder: Path | str) -> tuple[dict, dict[str, np.ndarray]]:
    """A sweep's results.json and the embedding its figures draw: the median runs' if the folder has them, else run 0's
    ({} if none)."""
    folder = Path(folder)
    results = json.loads((folder / "results.json").read_text())
    median = load_embedding(folder / MEDIAN)
    return results, median or load_embedding(folder / EMBEDDING)


def load_embedding(path: Path | str) -> dict[str, np.ndarray]:
    """The arrays of an embedding file ({} if there is none)."""
    path = Path(path)
    if not path.exists():
        return {}
    with np.load(path) as z:
        return {k: z[k] for k in z.files}
