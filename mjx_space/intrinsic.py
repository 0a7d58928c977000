"""Intrinsic dimension without a threshold: scikit-dimension's TwoNN, MLE (Levina-Bickel) and local PCA on a point cloud,
such as h or p on the motor sample (`explore.motor_sample`)."""

from __future__ import annotations

import warnings

import numpy as np

ESTIMATORS = ("twonn", "mle", "lpca")
NEIGHBOURS = 50  # local PCA's neighbourhood


def estimate(x: np.ndarray) -> dict[str, float]:
    """{estimator: dimension} of the points x (N, D): TwoNN, MLE, and the median over the points of local PCA's count."""
    import skdim

    x = np.asarray(x, np.float64)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return {"twonn": float(skdim.id.TwoNN().fit(x).dimension_), "mle": float(skdim.id.MLE().fit(x).dimension_),
                "lpca": float(np.median(skdim.id.lPCA().fit_pw(x, n_neighbors=NEIGHBOURS, n_jobs=1).dimension_pw_))}
