"""What a run's h holds beyond D, from its embedding on the grid (h, p and m): per principal direction of h, whether it
is a direction of space (affine in p), a bend (a polynomial in p) or neither; h's dimensions split into its part affine
in p and the rest; and, where the first motor turns the sensor a full circle, whether h closes it.

These are per-run measures of a study (`mjx_space.study`), computed from the embedding files a sweep writes, in numpy.
"""

from __future__ import annotations

import json
from itertools import combinations_with_replacement
from pathlib import Path

import numpy as np
from scipy.spatial.distance import pdist
from sklearn.linear_model import Ridge
from sklearn.metrics import r2_score

from mjx_space.files import atomic_write, npz_bytes
from mjx_space.intrinsic import SKDIM_VERSION, estimate, twonn_scales
from mjx_space.metric import between, dissimilarity
from mjx_space.results import DIM_SHARE
from mjx_space.similarity import MEASURES as SIMILARITY
from mjx_space.similarity import of_embedding as similarity_of
from mjx_space.similarity import subsample

DEGREE = 3
FAITHFUL = 5  # the degree of the polynomial in p that tells whether h is a function of the sensor's position at all
AWAY = 1 / 3  # the grid's states away from the ends of the first motor's range: |m_1| <= AWAY
FILE = "shape.json"
LEGACY = "directions.json"  # the same content, as the dimension study's first publication named it
MEASURES = {
    "dim_h_affine": "h's dimensions an affine function of p gives (count over a tenth of h's first singular value)",
    "dim_h_rest": "h's dimensions beyond that affine part (bends, anything else)",
    "r2_h_affine": "R^2 of h on an affine function of p",
    "r2_h_poly": f"R^2 of h on a polynomial of degree {FAITHFUL} in p",
    "wrap_gap": "h's gap between the first motor's ends over its median distance (0: h closes the circle)",
    "D0_away": f"D0 on the grid's states with |m_1| <= {AWAY:.2g}",
    "D10_away": f"D10 on the grid's states with |m_1| <= {AWAY:.2g}",
    "r2_affine_away": f"R^2 of h on an affine function of p on the states with |m_1| <= {AWAY:.2g}",
    **{
        f"id_{e}_{x}": f"{e} intrinsic dimension of {x} on the motor sample"
        for e in ("twonn", "mle", "lpca")
        for x in ("h", "p")
    },
    **{
        f"id_twonn{s}_{x}": f"TwoNN of {x} on the motor sample, {what}"
        for s, what in (
            ("_discard1", "the largest 1% of ratios discarded"),
            ("_discard25", "the largest 25% of ratios discarded"),
            ("_discard50", "the largest 50% discarded"),
            ("_every2", "on every 2nd point"),
            ("_every4", "on every 4th point"),
        )
        for x in ("h", "p")
    },
    "probe_r2": "R^2 of p decoded from h by ridge regression, fitted on one half of the grid, scored on the other",
    **SIMILARITY,
}
NEWEST = "cka"  # a measure every shape file written by this version holds: one without it is computed again
RIDGE = 1e-3  # the probe's ridge penalty, on h standardised


def probe(h: np.ndarray, p: np.ndarray) -> float:
    """The linear probe of representation learning: p decoded from h (standardised) by ridge regression fitted on a
    fixed random half of the grid (numpy seed 0), its R^2 (variance-weighted over p's coordinates) on the other half."""
    h = (h - h.mean(0)) / (h.std(0) + 1e-12)
    half = np.random.default_rng(0).permutation(len(h)) < len(h) // 2
    fit = Ridge(alpha=RIDGE).fit(h[half], p[half])
    return float(r2_score(p[~half], fit.predict(h[~half]), multioutput="variance_weighted"))


def polynomial(x: np.ndarray, degree: int) -> np.ndarray:
    """Every monomial of x's columns up to degree, the constant included: the regressors of a polynomial fit."""
    cols = [np.ones(len(x))]
    for d in range(1, degree + 1):
        cols += [np.prod(x[:, list(c)], axis=1) for c in combinations_with_replacement(range(x.shape[1]), d)]
    return np.stack(cols, axis=1)


def r2(x: np.ndarray, y: np.ndarray) -> float:
    """The share of y's variance (all its columns together) a least-squares fit on x's columns explains."""
    fit = x @ np.linalg.lstsq(x, y, rcond=None)[0]
    return float(1 - np.sum((y - fit) ** 2) / np.sum((y - y.mean(0)) ** 2))


def directions(h: np.ndarray, p: np.ndarray) -> list[dict]:
    """Per principal direction of h: its singular value over the first, and the R^2 of its coordinate on an affine
    function of p, on a cubic of p and, where p is 3-D, on a cubic of p's (x, y) alone (low: the direction needs the
    height)."""
    h, p = h - h.mean(0), p - p.mean(0)
    p = p / np.abs(p).max()
    affine, cubic = polynomial(p, 1), polynomial(p, DEGREE)
    cubic_xy = polynomial(p[:, :2], DEGREE) if p.shape[1] == 3 else None
    _, sv, vt = np.linalg.svd(h, full_matrices=False)
    out = []
    for k, v in enumerate(vt):
        c = h @ v
        d = {"sv_over_first": float(sv[k] / sv[0]), "r2_affine": r2(affine, c), "r2_cubic": r2(cubic, c)}
        if cubic_xy is not None:
            d["r2_cubic_xy"] = r2(cubic_xy, c)
        out.append(d)
    return out


def split(h: np.ndarray, p: np.ndarray) -> dict:
    """h's part an affine function of p gives and the rest: each one's singular values over h's first and their counts
    over DIM_SHARE; and the R^2 of all of h on an affine function of p and on a polynomial of degree FAITHFUL."""
    h, p = h - h.mean(0), p - p.mean(0)
    p = p / np.abs(p).max()
    x = polynomial(p, 1)
    affine = x @ np.linalg.lstsq(x, h, rcond=None)[0]
    first = np.linalg.svd(h, compute_uv=False)[0]
    sv_affine = np.linalg.svd(affine, compute_uv=False) / first
    sv_rest = np.linalg.svd(h - affine, compute_uv=False) / first
    return {
        "sv_affine": sv_affine.tolist(),
        "sv_rest": sv_rest.tolist(),
        "dim_h_affine": int(np.sum(sv_affine > DIM_SHARE)),
        "dim_h_rest": int(np.sum(sv_rest > DIM_SHARE)),
        "r2_h_affine": r2(x, h),
        "r2_h_poly": r2(polynomial(p, FAITHFUL), h),
    }


WRAP_POINTS = 4096  # wrap_gap's median distance over a fixed draw of this many of the grid's states where it has more


def wrap(h: np.ndarray, p: np.ndarray, m: np.ndarray) -> dict:
    """Where the first motor turns the sensor a full circle (m_1 = -1 and +1 put it at one place): h's median distance
    between the grid's states that differ in m_1's end alone over its median distance between grid states (WRAP_POINTS
    of them at most: every grid of the committed studies has fewer, the sensory control's pooled 24,010 more); and D0,
    D10 and the R^2 of h affine in p on the states away from those ends. Empty for another body."""
    rest = [tuple(np.round(row[1:], 4)) for row in m]
    ends = {rest[i]: i for i in np.flatnonzero(np.isclose(m[:, 0], -1))}
    pairs = np.array(
        [(ends[rest[i]], i) for i in np.flatnonzero(np.isclose(m[:, 0], 1)) if rest[i] in ends], int
    ).reshape(-1, 2)
    a, b = pairs.T
    if not len(pairs) or np.abs(p[a] - p[b]).max() > 1e-4:
        return {}
    away = np.abs(m[:, 0]) <= AWAY + 1e-6
    d0, d10 = np.asarray(dissimilarity(h[away], p[away], np.array([0.0, 10.0])), np.float64)
    spread = np.median(pdist(h[subsample(len(h), WRAP_POINTS)]))
    return {
        "wrap_gap": float(np.median(np.linalg.norm(h[a] - h[b], axis=1)) / spread),
        "D0_away": float(d0),
        "D10_away": float(d10),
        "r2_affine_away": r2(polynomial(p[away], 1), h[away]),
    }


def height(embedding: Path, modes: tuple[str, ...]) -> dict[str, dict]:
    """Per mode, how the median run's h (a sweep's embedding_median.npz) holds the sensor's height: R^2 of h on p's (x,
    y) and on (x, y, z), the height's gain in h (its column of the regression) over x's and y's, and the share of that
    column off the plane of the x and y columns (0: the height folded into h's plane)."""
    out = {}
    with np.load(embedding) as z:
        p = z["p"].astype(np.float64) - z["p"].mean(0)
        for mode in modes:
            if mode not in z.files:
                continue
            h = z[mode].astype(np.float64) - z[mode].mean(0)
            a = np.linalg.lstsq(p, h, rcond=None)[0]
            a_xy, a_z = a[:2].T, a[2]
            off = a_z - a_xy @ np.linalg.lstsq(a_xy, a_z, rcond=None)[0]
            out[mode] = {
                "run": int(z[f"run_{mode}"]),
                "r2_xy": r2(p[:, :2], h),
                "r2_xyz": r2(p, h),
                "z_gain_over_xy": float(np.linalg.norm(a_z) / np.linalg.norm(a_xy, axis=0).mean()),
                "z_off_plane": float(np.linalg.norm(off) / np.linalg.norm(a_z)),
            }
    return out


def of_embedding(h: np.ndarray, p: np.ndarray, m: np.ndarray, sample_h: np.ndarray | None = None) -> dict:
    """Every shape measure of one run and mode's h on the grid, and the intrinsic dimensions of h on the motor sample
    where the embedding has it."""

    h, p, m = (np.asarray(x, np.float64) for x in (h, p, m))
    out = {"directions": directions(h, p), **split(h, p), **wrap(h, p, m), "probe_r2": probe(h, p)}
    out |= similarity_of(h, p)
    if sample_h is not None:
        out |= {f"id_{k}_h": v for k, v in (estimate(sample_h) | twonn_scales(sample_h)).items()}
        out["skdim"] = SKDIM_VERSION
    return out


def of_sweep(folder: Path, modes: tuple[str, ...]) -> dict[str, dict[str, dict]] | None:
    """{run: {mode: of_embedding(...)}} of a sweep's folder: as written before (FILE, or LEGACY, holding NEWEST), else
    from its checkpoints' embeddings or RUNS_H, then written to FILE; None where it has neither."""

    folder = Path(folder)
    runs = embeddings(folder)
    for name in (FILE, LEGACY):
        if (folder / name).exists():
            found = json.loads((folder / name).read_text())
            if not runs or all(NEWEST in by_mode for run in found.values() for by_mode in run.values()):
                return found
    if not runs:
        return None
    out, of_p = {}, {}  # p's dimensions, once per motor sample (every run of a sweep shares one)
    for run, z in sorted(runs.items()):
        ids_p = {}
        if "sample_p" in z:
            key = z["sample_p"].tobytes()
            if key not in of_p:
                of_p[key] = {f"id_{k}_p": v for k, v in (estimate(z["sample_p"]) | twonn_scales(z["sample_p"])).items()}
            ids_p = of_p[key]
        out[str(run)] = {
            mode: of_embedding(z[mode], z["p"], z["m"], z.get(f"sample_{mode}")) | ids_p for mode in modes if mode in z
        }
    if (folder / "results.json").exists():
        atomic_write(folder / FILE, json.dumps(out) + "\n")
    return out


PAIRS = "pairs.json"
PAIR_MEASURES = {
    "hdist_D0": (
        "D0 of this run's h against the same run's h in the other setting, after the affine fit, both ways averaged"
    ),
    "hdist_D10": "the same with D10",
    "procrustes": "the Procrustes disparity of this run's h and the same run's h in the other setting",
}


RUNS_H = "runs_h.npz"  # every run's h on the grid and on the motor sample, kept beside a finished sweep's results


def embeddings(folder: Path) -> dict[int, dict[str, np.ndarray]]:
    """{run: its embedding's arrays}: from its checkpoints, else from its published RUNS_H ({} if neither)."""
    files = {int(f.stem[4:]): f for f in (Path(folder) / "checkpoints" / "embeddings").glob("run_*.npz")}
    if files:
        out = {}
        for run, f in files.items():
            with np.load(f) as z:
                out[run] = {k: z[k] for k in z.files}
        return out
    if not (Path(folder) / RUNS_H).exists():
        return {}
    with np.load(Path(folder) / RUNS_H) as z:
        shared = {k: z[k] for k in ("m", "p", "sample_p") if k in z.files}
        runs = sorted({int(k.split("_")[1]) for k in z.files if k.startswith("run_")})
        return {
            run: shared | {k.split("_", 2)[2]: z[k] for k in z.files if k.startswith(f"run_{run}_")} for run in runs
        }


def publish_runs(folder: Path) -> Path | None:
    """Write RUNS_H beside a finished sweep's results: every run's h per mode on the grid and on the motor sample, and
    the grid's m and p once, so that its shape and pair measures can be computed without its checkpoints."""

    runs = embeddings(folder)
    if not runs or not (Path(folder) / "results.json").exists():
        return None
    first = next(iter(runs.values()))
    arrays = {k: first[k] for k in ("m", "p", "sample_p") if k in first}
    for run, z in runs.items():
        arrays |= {
            f"run_{run}_{k}": v
            for k, v in z.items()
            if k not in ("m", "p", "sample_p", "sample_m", "yaw") and not k.startswith("q_")
        }
    return atomic_write(Path(folder) / RUNS_H, npz_bytes(arrays))


def of_pair(folder: Path, label: str, other: str, modes: tuple[str, ...]) -> dict[str, dict[str, dict]] | None:
    """{run: {mode: between(h, h of the same run in other)}} of setting label in a study's folder: as written before in
    label's PAIRS, else from both settings' checkpoints' embeddings, then written there; None where neither exists."""

    path = Path(folder) / label / PAIRS
    cached = json.loads(path.read_text()) if path.exists() else {}
    if other in cached:
        return cached[other]
    mine, theirs = embeddings(Path(folder) / label), embeddings(Path(folder) / other)
    runs = sorted(set(mine) & set(theirs))
    if not runs:
        return None
    out = {}
    for run in runs:
        a, b = mine[run], theirs[run]
        out[str(run)] = {
            mode: between(a[mode].astype(np.float64), b[mode].astype(np.float64))
            for mode in modes
            if mode in a and mode in b
        }
    if (Path(folder) / label / "results.json").exists() and (Path(folder) / other / "results.json").exists():
        atomic_write(path, json.dumps(cached | {other: out}) + "\n")
    return out
