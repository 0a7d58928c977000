"""The pure functions step by step: under `jax.disable_jit()` they give what their compiled programs give.

So a user can debug any of them with print or pdb on small batches, and nothing depends on being traced.
"""

import jax
import numpy as np
import pytest
from test_train import synthetic

import mjx_space as ms
from mjx_space.config import make_config
from mjx_space.explore import explore
from mjx_space.train import make_train

KEY = jax.random.PRNGKey(3)


def both(fn):
    """fn() compiled as usual, then again with jit disabled (as numpy arrays)."""
    compiled = jax.tree.map(np.asarray, fn())
    with jax.disable_jit():
        eager = jax.tree.map(np.asarray, fn())
    return compiled, eager


@pytest.mark.slow
def test_sensor_position_without_jit():
    m = np.array([[0.1, -0.5, 0.9, 0.0], [-1.0, 1.0, 0.3, 0.7]], np.float32)
    compiled, eager = both(lambda: ms.sensor_position(m, (0.5, -0.25)))
    np.testing.assert_allclose(eager, compiled, atol=1e-5)


@pytest.mark.slow
def test_explore_and_its_rendering_without_jit():
    """The exploration renders every image it returns: its pixels under disable_jit are the compiled ones (to one
    level)."""
    compiled, eager = both(lambda: explore(KEY, n_rooms=1, n_transitions=3, resolution=8)[1])
    for a, b in zip(jax.tree.leaves(compiled), jax.tree.leaves(eager)):
        if a.dtype == np.uint8:
            assert np.abs(a.astype(int) - b.astype(int)).max() <= 1
        else:
            np.testing.assert_allclose(b, a, atol=1e-5)


@pytest.mark.slow
def test_a_training_chunk_and_the_metric_without_jit():
    cfg = make_config(
        {
            "n_rooms": 1,
            "n_transitions": 128,
            "n_epochs": 1,
            "batch_size": 128,
            "grid_n": 3,
            "n_alphas": 3,
            "precision": "float32",
        }
    )  # bfloat16 rounds differently when products are fused
    t = make_train(cfg)
    data = synthetic(128)
    state = t.parts.init(KEY)
    compiled, eager = both(lambda: t.chunk(state, data, 1))
    np.testing.assert_allclose(eager[1], compiled[1], rtol=1e-4)
    for a, b in zip(jax.tree.leaves(compiled[0].params), jax.tree.leaves(eager[0].params)):
        np.testing.assert_allclose(b, a, rtol=1e-3, atol=1e-5)
    compiled, eager = both(lambda: t.evaluate(state.params))
    for key in ("D0", "D10", "profile", "h", "q"):
        np.testing.assert_allclose(eager[key], compiled[key], rtol=1e-4, atol=1e-6)
