"""The dimension estimators on known manifolds sampled as the motor sample is (4,096 independent uniform draws, seed 0),
and the Jacobian's singular values against closed forms."""

import jax.numpy as jnp
import numpy as np
import pytest

from mjx_space.explore import motor_sample
from mjx_space.intrinsic import estimate, local_pca
from mjx_space.train import jacobian_singular_values


def manifolds(seed: int) -> dict[str, tuple[np.ndarray, int]]:
    """A plane, a bent sheet (a swiss roll) and a ball, each a map of the motor sample's first two or three motors."""
    u2 = (np.asarray(motor_sample(2)) + 1) / 2
    u3 = np.asarray(motor_sample(3))
    a = np.random.default_rng(seed).normal(size=(2, 3))
    t = 3 * np.pi * (0.5 + u2[:, 0])
    return {
        "plane": (u2 @ a, 2),
        "bent sheet": (np.c_[t * np.cos(t), 10 * u2[:, 1], t * np.sin(t)], 2),
        "ball": (u3[np.linalg.norm(u3, axis=1) <= 1], 3),
    }


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_each_estimator_finds_the_dimension_of_known_manifolds(seed):
    """TwoNN and MLE within 0.25 of the dimension (measured on these samples, seeds 0-2: 1.94-2.04 for the plane and the
    sheet, 2.82 and 2.91 for the ball, whose boundary lowers both), local PCA exactly."""
    for name, (x, dim) in manifolds(seed).items():
        got = estimate(x)
        assert abs(got["twonn"] - dim) < 0.25 and abs(got["mle"] - dim) < 0.25, (name, got)
        assert got["lpca"] == dim, (name, got)


def test_an_evenly_spread_sample_would_bias_the_neighbour_estimators():
    """Why the sample is independent draws: on scrambled Sobol' points the plane's TwoNN is near 3."""
    from scipy.stats import qmc

    u = qmc.Sobol(2, scramble=True, seed=0).random(4096)
    assert estimate(u @ np.random.default_rng(0).normal(size=(2, 3)))["twonn"] > 2.5


def test_the_sample_is_fixed_and_uniform():
    m = np.asarray(motor_sample(4))
    assert m.shape == (4096, 4) and np.array_equal(m, np.asarray(motor_sample(4)))
    assert m.min() >= -1 and m.max() <= 1 and np.all(np.abs(m.mean(0)) < 0.05)
    assert len(np.unique(m[:, 0])) == 4096  # no lattice ties


def test_jacobian_singular_values_against_closed_forms():
    m = motor_sample(2)
    a = jnp.array([[3.0, 0.0], [1.0, 2.0], [0.0, 1.0]])
    np.testing.assert_allclose(
        jacobian_singular_values(lambda x: x @ a.T, m), np.linalg.svd(np.asarray(a), compute_uv=False), rtol=1e-5
    )
    # h = (m1^2, m1 m2): dh/dm = [[2 m1, 0], [m2, m1]]
    mm = np.asarray(m, np.float64)
    jac = np.stack([np.stack([2 * mm[:, 0], np.zeros(len(mm))], -1), np.stack([mm[:, 1], mm[:, 0]], -1)], 1)
    expected = np.linalg.svd(jac, compute_uv=False).mean(0)
    got = jacobian_singular_values(lambda x: jnp.stack([x[:, 0] ** 2, x[:, 0] * x[:, 1]], -1), m)
    np.testing.assert_allclose(got, expected, rtol=1e-4)


def test_local_pca_is_scikit_dimensions_pointwise_count():
    import skdim

    for name, (x, _) in manifolds(0).items():
        x = x[::4]
        np.testing.assert_array_equal(
            local_pca(x), skdim.id.lPCA().fit_pw(x, n_neighbors=50, n_jobs=1).dimension_pw_, err_msg=name
        )


def test_twonn_over_scales_tells_a_plane_from_a_plane_with_small_noise():
    """On a flat square TwoNN reads 2 at every scale; with 1% off-plane noise it reads more at the finest scale and
    falls towards 2 as the neighbours grow farther apart (every 4th point): the guard of claim 2. The tolerances from
    six seeds: the flat square's largest deviation from 2 was 0.16, the noisy one's finest estimate 2.70 to 2.82."""
    from mjx_space.intrinsic import twonn_scales

    rng = np.random.default_rng(0)
    flat = rng.uniform(-1, 1, (4096, 2))
    noisy = np.c_[flat, 0.01 * rng.normal(size=4096)]
    plane, bumpy = twonn_scales(flat), twonn_scales(noisy)
    assert all(abs(v - 2) < 0.25 for v in plane.values()), plane
    assert bumpy["twonn_discard1"] > 2.4
    assert bumpy["twonn_every4"] < bumpy["twonn_every2"] < bumpy["twonn_discard1"]
