"""The warp: a smooth bijection of the room, the world sensed at W(x), the truth and the motors untouched."""

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from mjx_space.body import Body
from mjx_space.builtin_worlds import world
from mjx_space.config import make_config
from mjx_space.explore import explore_program, grid_positions
from mjx_space.metric import dissimilarity
from mjx_space.scene import SensorPose
from mjx_space.types import Exploration
from mjx_space.warp import RADIUS, swirl


def numpy_swirl(xy, strength, sign=1.0):
    r = np.linalg.norm(xy, axis=-1)
    a = sign * strength * np.clip(1 - r / RADIUS, 0, 1) ** 2
    return np.stack([np.cos(a) * xy[:, 0] - np.sin(a) * xy[:, 1], np.sin(a) * xy[:, 0] + np.cos(a) * xy[:, 1]], -1)


def test_swirl_is_a_bijection_of_the_room_that_keeps_each_radius():
    xy = np.random.default_rng(0).uniform(-RADIUS, RADIUS, (2000, 2))
    w = np.asarray(swirl(jnp.asarray(xy), 3.0), np.float64)
    assert np.allclose(w, numpy_swirl(xy, 3.0), atol=1e-5)
    assert np.allclose(np.linalg.norm(w, axis=1), np.linalg.norm(xy, axis=1), atol=1e-5)
    back = numpy_swirl(w, 3.0, sign=-1.0)  # the inverse: each circle turned back by its own angle
    assert np.allclose(back, xy, atol=1e-4)
    outside = np.array([[RADIUS, 0.1], [-3.4, -3.4]])
    assert np.allclose(np.asarray(swirl(jnp.asarray(outside), 3.0)), outside, atol=1e-6)
    a = 3.0 * (1 - 1.0 / RADIUS) ** 2  # the turn at radius 1 m, (0, 1) taken to (-sin a, cos a)
    assert np.allclose(np.asarray(swirl(jnp.asarray([[0.0, 1.0]]), 3.0)), [[-np.sin(a), np.cos(a)]], atol=1e-6)


def test_the_warp_of_the_studies_is_five_times_the_trained_d0_on_the_grid():
    """The design's demand: D0(W(p), p) on the paper's grid at least 5 x the trained D0 (0.0067 at the paper's size)."""
    _, p = grid_positions(7, Body.of(make_config({})))
    w = numpy_swirl(np.asarray(p, np.float64), 3.0)
    assert float(dissimilarity(jnp.asarray(w), p)) > 5 * 0.0067


@pytest.mark.slow
def test_the_world_is_sensed_at_the_warped_eye_and_the_truth_is_kept():
    spec = Exploration(n_rooms=1, n_transitions=32, modes=("nominal",), resolution=4)
    warped = dataclasses.replace(spec, warp=3.0)
    key = jax.random.key(4)
    rooms, plain = explore_program(key, spec)
    _, data = explore_program(key, warped)
    for f in ("m_t", "m_tp1", "p_t", "p_tp1", "base_t", "base_tp1"):
        assert np.array_equal(getattr(plain, f), getattr(data, f)), f
    eye = np.asarray(data.p_t[0] + data.base_t[0], np.float64)
    env = jax.tree.map(lambda x: x[0], rooms)
    at_w = world("room").sense(env, SensorPose(jnp.asarray(numpy_swirl(eye, 3.0), jnp.float32)[None]), 4)
    at_w = np.asarray(at_w).reshape(32, -1)
    assert np.mean(np.abs(at_w.astype(int) - np.asarray(data.s_t[0]).astype(int)) <= 1) > 0.99
    assert not np.array_equal(np.asarray(plain.s_t), np.asarray(data.s_t))


def test_warp_is_checked():
    with pytest.raises(Exception, match="warp"):
        make_config({"warp": -1})
    with pytest.raises(Exception, match="warp"):
        make_config({"warp": 7})
    assert make_config({"warp": 3}).warp == 3.0
