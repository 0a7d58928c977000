"""The measures of representational similarity against independent numpy computations and known cases."""

import numpy as np
import pytest
from scipy.stats import rankdata

from mjx_space import similarity

RNG = np.random.default_rng(0)
P = RNG.uniform(-1, 1, (600, 2))
M = np.array([[2.0, 0.0], [0.0, 0.5]])


def pairwise(x):
    return np.sqrt(((x[:, None] - x[None]) ** 2).sum(-1))


def test_rsa_is_spearman_of_the_distances():
    h = np.c_[np.sin(2 * P[:, 0]), P[:, 1] ** 3, P[:, 0] * P[:, 1]]
    iu = np.triu_indices(len(P), 1)
    a, b = rankdata(pairwise(h)[iu]), rankdata(pairwise(P)[iu])
    assert similarity.rsa(h, P) == pytest.approx(np.corrcoef(a, b)[0, 1], abs=1e-10)


@pytest.mark.slow
def test_dcor_against_the_double_centred_formula():
    h = P @ M.T + 0.3 * RNG.normal(size=(len(P), 2))

    def centred(x):
        d = pairwise(x)
        return d - d.mean(0) - d.mean(1)[:, None] + d.mean()

    a, b = centred(h), centred(P)
    expected = np.sqrt((a * b).mean() / np.sqrt((a * a).mean() * (b * b).mean()))
    assert similarity.distance_correlation(h, P) == pytest.approx(expected, rel=1e-8)


def test_cka_against_hsic_with_linear_kernels():
    h = RNG.normal(size=(len(P), 3)) + np.c_[P, P[:, :1]]
    n = len(P)
    c = np.eye(n) - 1 / n
    kh, kp = c @ h @ h.T @ c, c @ P @ P.T @ c
    expected = np.trace(kh @ kp) / np.sqrt(np.trace(kh @ kh) * np.trace(kp @ kp))
    assert similarity.linear_cka(h, P) == pytest.approx(expected, rel=1e-10)


@pytest.mark.slow
def test_an_affine_copy_reads_as_space_and_noise_does_not():
    rotation = np.array([[np.cos(0.7), -np.sin(0.7)], [np.sin(0.7), np.cos(0.7)]])
    copy = similarity.of_embedding(3 * P @ rotation.T + 5, P)
    assert copy["rsa"] == pytest.approx(1.0, abs=1e-12)
    assert copy["dcor"] == pytest.approx(1.0, abs=1e-12)
    assert copy["cka"] == pytest.approx(1.0, abs=1e-12)
    assert copy["anisotropy"] == pytest.approx(1.0, abs=1e-9)
    noise = similarity.of_embedding(RNG.normal(size=(len(P), 3)), P)
    assert abs(noise["rsa"]) < 0.05 and noise["dcor"] < 0.15 and noise["cka"] < 0.02


@pytest.mark.slow
def test_a_stretch_is_seen_by_anisotropy_and_cka_but_not_by_d():
    h = P @ M.T  # x doubled, y halved: D is 0, the map from h to p stretches 4:1
    out = similarity.of_embedding(h, P)
    assert out["anisotropy"] == pytest.approx(4.0, rel=1e-9)
    # p isotropic: CKA = ||M||_F^2 / (||M^2||_F ||I||_F) = 4.25 / (4.0078 sqrt 2) = 0.750, up to the sample's spread
    assert out["cka"] == pytest.approx(4.25 / (np.sqrt(16 + 1 / 16) * np.sqrt(2)), abs=0.03)
    assert out["rsa"] < 0.9


def test_a_warp_lowers_rsa_below_an_affine_copys():
    warp = np.c_[np.tanh(3 * P[:, 0]), P[:, 1] + 0.8 * P[:, 0] ** 2]
    assert similarity.rsa(P + 1, P) == pytest.approx(1.0)
    assert similarity.rsa(warp, P) < 0.95
