"""TwoNN (Facco et al. 2017) on a sweep's embedding: is an intrinsic-dimension estimator worth adding beside the
spectra?

    python scripts/twonn.py docs/quick/embedding_median.npz docs/dimension/quick_jaco/embedding_median.npz

For each point, mu = (distance to its second nearest neighbour) / (to its first); under a locally
uniform density of dimension d, P(mu > x) = x^-d, so d is the slope of -log(1 - F(mu)) against log(mu)
through the origin, the largest tenth of the mu left out (the estimator's usual fit). Points closer than
1e-5 count as one (the planar grid's 2,401 states reach 37 positions). Prints d for p, for each mode's h,
and for h averaged over the states that share a position.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
from scipy.spatial import cKDTree

DECIMALS = 5
DISCARD = 0.1


def distinct(x: np.ndarray) -> np.ndarray:
    """x's rows, those equal to DECIMALS decimals once."""
    return np.unique(np.round(np.asarray(x, np.float64), DECIMALS), axis=0)


def twonn(x: np.ndarray, discard: float = DISCARD) -> float:
    """The TwoNN estimate of the intrinsic dimension of the points x (n, D); nan where neighbours tie (a lattice)."""
    x = distinct(x)
    dist, _ = cKDTree(x).query(x, k=3)
    mu = np.sort(dist[:, 2] / dist[:, 1])
    n = len(mu)
    keep = int(n * (1 - discard))
    log_mu = np.log(mu[:keep])
    log_tail = -np.log(1 - np.arange(1, keep + 1) / n)
    if not np.any(log_mu > 0):
        return float("nan")  # every kept point's two nearest neighbours are equally far: a lattice, no slope to fit
    return float(np.sum(log_mu * log_tail) / np.sum(log_mu**2))


def report(path: str) -> list[str]:
    """The estimates for one embedding file."""
    z = np.load(path)
    p = z["p"]
    positions, which = np.unique(np.round(p.astype(np.float64), DECIMALS), axis=0, return_inverse=True)
    which = which.ravel()
    lines = [
        f"{path}: {len(p)} states, {len(positions)} distinct positions p in {p.shape[1]}-D",
        f"  p: {twonn(p):.2f}",
    ]
    for mode in ("nominal", "static", "dynamic"):
        if mode in z.files:
            h = z[mode]
            per_position = np.stack([h[which == i].mean(0) for i in range(len(positions))])
            lines.append(
                f"  h {mode}: {twonn(h):.2f} (its {len(positions)} means per position: {twonn(per_position):.2f})"
            )
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("files", nargs="+")
    for path in parser.parse_args(argv).files:
        print("\n".join(report(path)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
