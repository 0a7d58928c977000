"""What a run's h holds beyond D, from its embedding on the grid (h, p and m): per principal direction of h, whether it is
a direction of space (affine in p), a bend (a polynomial in p) or neither; h's dimensions split into its part affine in p
and the rest; and, where the first motor turns the sensor a full circle, whether h closes it.

These are per-run measures of a study (`mjx_space.studies`), computed from the embedding files a sweep writes, in numpy.
"""

from __future__ import annotations

import json
from itertools import combinations_with_replacement
from pathlib import Path

import numpy as np

from mjx_space.results import DIM_SHARE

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
    **{f"id_{e}_{x}": f"{e} intrinsic dimension of {x} on the motor sample" for e in ("twonn", "mle", "lpca") for x in ("h", "p")},
}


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
    """Per principal direction of h: its singular value over the first, and the R^2 of its coordinate on an affine function
    of p, on a cubic of p and, where p is 3-D, on a cubic of p's (x, y) alone (low: the direction needs the height)."""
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
    """h's part an affine function of p gives and the rest: each one's singular values over h's first and their counts over
    DIM_SHARE; and the R^2 of all of h on an affine function of p and on a polynomial of degree FAITHFUL."""
    h, p = h - h.mean(0), p - p.mean(0)
    p = p / np.abs(p).max()
    x = polynomial(p, 1)
    affine = x @ np.linalg.lstsq(x, h, rcond=None)[0]
    first = np.linalg.svd(h, compute_uv=False)[0]
    sv_affine = np.linalg.svd(affine, compute_uv=False) / first
    sv_rest = np.linalg.svd(h - affine, compute_uv=False) / first
    return {"sv_affine": sv_affine.tolist(), "sv_rest": sv_rest.tolist(),
            "dim_h_affine": int(np.sum(sv_affine > DIM_SHARE)), "dim_h_rest": int(np.sum(sv_rest > DIM_SHARE)),
            "r2_h_affine": r2(x, h), "r2_h_poly": r2(polynomial(p, FAITHFUL), h)}


def wrap(h: np.ndarray, p: np.ndarray, m: np.ndarray) -> dict:
    """Where the first motor turns the sensor a full circle (m_1 = -1 and +1 put it at one place): h's median distance between
    the grid's states that differ in m_1's end alone over its median distance between grid states; and D0, D10 and the R^2
    of h affine in p on the states away from those ends. Empty for another body."""
    from scipy.spatial.distance import pdist

    from mjx_space.metric import dissimilarity

    rest = [tuple(np.round(row[1:], 4)) for row in m]
    ends = {rest[i]: i for i in np.flatnonzero(np.isclose(m[:, 0], -1))}
    pairs = np.array([(ends[rest[i]], i) for i in np.flatnonzero(np.isclose(m[:, 0], 1)) if rest[i] in ends], int).reshape(-1, 2)
    a, b = pairs.T
    if not len(pairs) or np.abs(p[a] - p[b]).max() > 1e-4:
        return {}
    away = np.abs(m[:, 0]) <= AWAY + 1e-6
    d0, d10 = np.asarray(dissimilarity(h[away], p[away], np.array([0.0, 10.0])), np.float64)
    return {"wrap_gap": float(np.median(np.linalg.norm(h[a] - h[b], axis=1)) / np.median(pdist(h))),
            "D0_away": float(d0), "D10_away": float(d10), "r2_affine_away": r2(polynomial(p[away], 1), h[away])}


def of_embedding(h: np.ndarray, p: np.ndarray, m: np.ndarray, sample_h: np.ndarray | None = None) -> dict:
    """Every shape measure of one run and mode's h on the grid, and the intrinsic dimensions of h on the motor sample
    where the embedding has it."""
    from mjx_space.intrinsic import estimate

    h, p, m = (np.asarray(x, np.float64) for x in (h, p, m))
    out = {"directions": directions(h, p), **split(h, p), **wrap(h, p, m)}
    if sample_h is not None:
        out |= {f"id_{k}_h": v for k, v in estimate(sample_h).items()}
    return out


def of_sweep(folder: Path, modes: tuple[str, ...]) -> dict[str, dict[str, dict]] | None:
    """{run: {mode: of_embedding(...)}} of a sweep's folder: as written before (FILE or LEGACY), else from its checkpoints'
    embeddings, then written to FILE; None where it has neither."""
    from mjx_space.files import atomic_write
    from mjx_space.intrinsic import estimate

    folder = Path(folder)
    for name in (FILE, LEGACY):
        if (folder / name).exists():
            return json.loads((folder / name).read_text())
    files = sorted((folder / "checkpoints" / "embeddings").glob("run_*.npz"), key=lambda f: int(f.stem[4:]))
    if not files:
        return None
    out = {}
    for f in files:
        with np.load(f) as z:
            sample = lambda key: z[key] if key in z.files else None  # noqa: E731
            ids_p = {f"id_{k}_p": v for k, v in estimate(z["sample_p"]).items()} if "sample_p" in z.files else {}
            out[f.stem[4:]] = {mode: of_embedding(z[mode], z["p"], z["m"], sample(f"sample_{mode}")) | ids_p
                               for mode in modes if mode in z.files}
    if (folder / "results.json").exists():
        atomic_write(folder / FILE, json.dumps(out) + "\n")
    return out
