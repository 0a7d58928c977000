"""D_alpha against a direct numpy computation of the paper's formula."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy.spatial.distance import pdist

from mjx_space.metric import dissimilarity, dissimilarity_reference_variant, singular_values


def paper_D(h, p, alpha):
    """The paper's formula, literally: regression of h on p, each distance set over its own max."""
    x = np.c_[p, np.ones(len(p))]
    q = x @ np.linalg.lstsq(x, h, rcond=None)[0]
    dh, dq = pdist(h), pdist(q)
    dh, dq = dh / dh.max(), dq / dq.max()
    return np.mean(np.abs(dh - dq) * np.exp(-alpha * dq))


def reference_D(h, p, alpha):
    """The reference code's variant, transcribed: |dh - dq| over max dh only, the weight's distance over max dq, plain
    mean."""
    x = np.c_[p, np.ones(len(p))]
    q = x @ np.linalg.lstsq(x, h, rcond=None)[0]
    dh, dq = pdist(h), pdist(q)
    return np.mean(np.abs(dh - dq) / dh.max() * np.exp(-alpha * dq / dq.max()))


@pytest.mark.parametrize("n, k", [(50, 3), (301, 2), (700, 5), (2401, 3)])
@pytest.mark.parametrize("alpha", [0.0, 1.0, 10.0])
@pytest.mark.parametrize("traced", [False, True], ids=["on-arrays", "in-jit"])
def test_matches_numpy(n, k, alpha, traced):
    """Called on arrays and inside jit, and with its block pairs split over the devices: each is the formula."""
    from mjx_space.metric import dissimilarity_split

    rng = np.random.default_rng(n + k)
    p = rng.uniform(-1.5, 1.5, (n, 2))
    h = np.c_[p @ rng.normal(size=(2, k)), np.zeros((n, 0))] + 0.3 * rng.normal(size=(n, k))
    wrap = jax.jit if traced else (lambda f: f)
    np.testing.assert_allclose(float(wrap(dissimilarity)(h, p, alpha)), paper_D(h, p, alpha), rtol=2e-4)
    if not traced:
        np.testing.assert_allclose(float(dissimilarity_split(h, p, alpha)), paper_D(h, p, alpha), rtol=2e-4)
    np.testing.assert_allclose(
        float(wrap(dissimilarity_reference_variant)(h, p, alpha)), reference_D(h, p, alpha), rtol=2e-4
    )


def test_blocked_path_for_large_n_matches_numpy():
    rng = np.random.default_rng(0)
    p = rng.uniform(-1, 1, (5003, 2))
    h = np.tanh(rng.normal(size=(5003, 3)))
    np.testing.assert_allclose(float(dissimilarity(h, p, 10.0)), paper_D(h, p, 10.0), rtol=1e-3)


def test_affine_image_of_p_is_zero_and_invariances():
    rng = np.random.default_rng(1)
    p = rng.uniform(-1, 1, (200, 2))
    a = rng.normal(size=(2, 3))
    assert float(dissimilarity(p @ a + 5.0, p, 0.0)) < 1e-5
    h = np.tanh(rng.normal(size=(200, 3)))
    rot = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    base = float(dissimilarity(h, p, 3.0))
    np.testing.assert_allclose(float(dissimilarity(7.0 * h @ rot - 2.0, p, 3.0)), base, rtol=1e-4)


def test_profile_is_the_vector_of_scalars():
    rng = np.random.default_rng(2)
    p, h = rng.uniform(-1, 1, (120, 2)), rng.normal(size=(120, 3))
    alphas = jnp.linspace(0, 10, 5)
    prof = np.asarray(dissimilarity(h, p, alphas))
    np.testing.assert_allclose(prof, [paper_D(h, p, float(a)) for a in alphas], rtol=2e-4)
    np.testing.assert_allclose(jax.jit(dissimilarity)(h, p, alphas), prof, rtol=2e-4)
    assert np.all(np.diff(prof) < 0)


def test_singular_values_match_numpy():
    x = np.random.default_rng(3).normal(size=(100, 3))
    np.testing.assert_allclose(singular_values(x), np.linalg.svd(x - x.mean(0), compute_uv=False), rtol=1e-4)


def test_bad_shapes():
    with pytest.raises(ValueError, match="h, p"):
        dissimilarity(np.zeros((10, 3)), np.zeros((9, 2)))
    with pytest.raises(ValueError, match="h, p"):
        dissimilarity(np.zeros((10, 3)), np.zeros(10))


def test_positions_of_any_dimension_as_for_a_turning_cameras_pose():
    rng = np.random.default_rng(4)
    p, h = rng.uniform(-1, 1, (150, 4)), rng.normal(size=(150, 3))
    for a in (0.0, 10.0):
        np.testing.assert_allclose(dissimilarity(h, p, a), paper_D(h, p, a), rtol=2e-4)


def test_explained_share_is_the_r2_of_the_regression():
    from mjx_space.metric import explained

    rng = np.random.default_rng(5)
    p = rng.uniform(-1, 1, (200, 2))
    h = np.c_[p @ rng.normal(size=(2, 3)) + 0.3 * rng.normal(size=(200, 3))]
    x = np.c_[p, np.ones(200)]
    resid = h - x @ np.linalg.lstsq(x, h, rcond=None)[0]
    np.testing.assert_allclose(explained(h, p), 1 - (resid**2).sum() / ((h - h.mean(0)) ** 2).sum(), rtol=1e-4)
