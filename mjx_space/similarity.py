"""How alike h and p are, by the field's measures of representational similarity, which see what D cannot.

D_alpha is blind to an affine map: an h stretched twice as far along x as along y, or one that is a smooth warp of
space with a small residual, reads as spatial. These measures each see another side: RSA (the rank correlation of
pairwise distances: any monotone warp of distance passes, an affine stretch does not), distance correlation (dcor:
0 only for independence), linear CKA (invariant to rotation and isotropic scaling, not to stretching), and the
anisotropy of the best affine map from h to p (1 for a similarity transform). In numpy, on one run's grid.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.distance import pdist
from scipy.stats import spearmanr

MEASURES = {
    "rsa": "spatial RSA: the Spearman correlation of h's pairwise distances with p's",
    "dcor": "the distance correlation of h and p (dcor)",
    "cka": "linear CKA of h and p",
    "anisotropy": "the ratio of the first and the last singular values of the affine map from h to p (1: isotropic)",
}
RSA_POINTS = 1200  # RSA and dcor on this many of the grid's points (a fixed draw): O(n^2) pairs, 0.7 M at this size


def subsample(n: int, k: int = RSA_POINTS) -> np.ndarray:
    """A fixed draw of k of n indices (numpy seed 0), sorted; all of them when n <= k."""
    if n <= k:
        return np.arange(n)
    return np.sort(np.random.default_rng(0).choice(n, k, replace=False))


def rsa(h: np.ndarray, p: np.ndarray) -> float:
    """Spearman's rho between h's and p's pairwise Euclidean distances (on `subsample`'s points)."""
    i = subsample(len(h))
    return float(spearmanr(pdist(h[i]), pdist(p[i])).statistic)


def distance_correlation(h: np.ndarray, p: np.ndarray) -> float:
    """Székely's distance correlation of h and p (the `dcor` library, on `subsample`'s points; imported here, as its
    import compiles numba functions for about 15 s)."""
    import dcor

    i = subsample(len(h))
    return float(dcor.distance_correlation(h[i], p[i]))


def linear_cka(h: np.ndarray, p: np.ndarray) -> float:
    """Linear CKA (Kornblith et al. 2019): ||p_c^T h_c||_F^2 / (||h_c^T h_c||_F ||p_c^T p_c||_F), columns centred."""
    h, p = h - h.mean(0), p - p.mean(0)
    return float(np.linalg.norm(p.T @ h) ** 2 / (np.linalg.norm(h.T @ h) * np.linalg.norm(p.T @ p)))


def anisotropy(h: np.ndarray, p: np.ndarray) -> float:
    """The least-squares affine map p ~ A h + b: A's first singular value over its dim_p-th (inf where A is rank
    deficient)."""
    x = np.column_stack([h - h.mean(0), np.ones(len(h))])
    a = np.linalg.lstsq(x, p, rcond=None)[0][:-1]
    sv = np.linalg.svd(a, compute_uv=False)
    k = min(p.shape[1], h.shape[1]) - 1
    return float(sv[0] / sv[k]) if sv[k] > 0 else float("inf")


def of_embedding(h: np.ndarray, p: np.ndarray) -> dict[str, float]:
    """Every measure of MEASURES for one run and mode's h on the grid."""
    h, p = np.asarray(h, np.float64), np.asarray(p, np.float64)
    return {
        "rsa": rsa(h, p),
        "dcor": distance_correlation(h, p),
        "cka": linear_cka(h, p),
        "anisotropy": anisotropy(h, p),
    }
