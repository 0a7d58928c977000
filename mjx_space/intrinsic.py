"""Intrinsic dimension without a threshold on the singular values of all of h: scikit-dimension's TwoNN and MLE
(Levina-Bickel), and local PCA, on a point cloud such as h or p on the motor sample (`explore.motor_sample`)."""

from __future__ import annotations

import warnings

import numpy as np
import skdim
from scipy.spatial import cKDTree

ESTIMATORS = ("twonn", "mle", "lpca")
NEIGHBOURS = 50  # local PCA's neighbourhood
FO_SHARE = 0.05  # local PCA counts the local variances over this share of the largest (Fukunaga-Olsen, skdim's default)


def local_pca(x: np.ndarray, k: int = NEIGHBOURS, share: float = FO_SHARE) -> np.ndarray:
    """Per point, the count of its k nearest neighbours' centred variances over share x the largest: skdim's
    `lPCA().fit_pw(x, n_neighbors=k)` (the same counts, `tests/test_intrinsic.py`), batched, some 40 times faster."""
    _, idx = cKDTree(x).query(x, k=k + 1)
    nb = x[idx[:, 1:]]
    var = np.linalg.svd(nb - nb.mean(1, keepdims=True), compute_uv=False) ** 2
    return np.sum(var > share * var[:, :1], axis=1)


def estimate(x: np.ndarray) -> dict[str, float]:
    """{estimator: dimension} of the points x (N, D): TwoNN, MLE and the median of local PCA's count over the points."""
    x = np.asarray(x, np.float64)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return {
            "twonn": float(skdim.id.TwoNN().fit(x).dimension_),
            "mle": float(skdim.id.MLE().fit(x).dimension_),
            "lpca": float(np.median(local_pca(x))),
        }
