"""Intrinsic dimension without a threshold on the singular values of all of h: scikit-dimension's TwoNN and MLE
(Levina-Bickel), and local PCA, on a point cloud such as h or p on the motor sample (`explore.motor_sample`)."""

from __future__ import annotations

import warnings
from importlib.metadata import version

import numpy as np
import skdim
from scipy.spatial import cKDTree

ESTIMATORS = ("twonn", "mle", "lpca")
SKDIM_VERSION = version("scikit-dimension")  # recorded beside every estimate (shape.json), named in the reports
DISCARDS = (0.01, 0.25, 0.5)  # TwoNN's share of the largest ratios discarded, beside the default 0.1 (none: log 0)
DECIMATIONS = (2, 4)  # TwoNN on every 2nd and 4th point of the sample: the neighbours at a larger scale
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


def twonn_scales(x: np.ndarray) -> dict[str, float]:
    """TwoNN over several scales, to tell a dimension from small off-manifold noise: the estimate with 1%, 25% and
    50% of the largest ratios discarded (`twonn_discard1`, ...; 10% is `estimate`'s), and at the default discard on
    every 2nd and 4th point (`twonn_every2`, `twonn_every4`: the nearest neighbours farther apart)."""
    x = np.asarray(x, np.float64)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = {
            f"twonn_discard{round(100 * f)}": float(skdim.id.TwoNN(discard_fraction=f).fit(x).dimension_)
            for f in DISCARDS
        }
        out |= {f"twonn_every{k}": float(skdim.id.TwoNN().fit(x[::k]).dimension_) for k in DECIMATIONS}
    return out
