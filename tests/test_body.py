"""The forward model through MJX against the closed form of a planar three-segment arm."""

import subprocess
import sys

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest

import mjx_space as ms
from mjx_space.body import body_model, motor_to_qpos


def closed_form(m, base):
    """Segment k points along theta_1 + ... + theta_k, theta_i = pi m_i; 0.5 m segments."""
    angles = np.cumsum(np.pi * np.asarray(m, np.float64)[..., :3], axis=-1)
    return np.stack([0.5 * np.cos(angles).sum(-1), 0.5 * np.sin(angles).sum(-1)], -1) + base


@pytest.mark.slow
def test_sensor_position_equals_closed_form():
    rng = np.random.default_rng(0)
    m = rng.uniform(-1, 1, (500, 4))
    base = rng.uniform(-1.5, 1.5, (500, 2))
    np.testing.assert_allclose(ms.sensor_position(m, base), closed_form(m, base), atol=2e-5)


@pytest.mark.slow
def test_known_postures():
    np.testing.assert_allclose(ms.sensor_position(np.zeros(4), np.zeros(2)), [1.5, 0.0], atol=1e-6)
    np.testing.assert_allclose(ms.sensor_position(np.array([0.5, 0, 0, 0]), np.zeros(2)), [0.0, 1.5], atol=1e-6)
    np.testing.assert_allclose(
        ms.sensor_position(np.array([0, 1, 0, 0.3]), np.array([1.0, 2.0])), [0.5, 2.0], atol=1e-6
    )


def test_distractor_changes_nothing():
    rng = np.random.default_rng(1)
    m = rng.uniform(-1, 1, (200, 4))
    m2 = m.copy()
    m2[:, 3] = rng.uniform(-1, 1, 200)
    np.testing.assert_array_equal(ms.sensor_position(m, np.zeros(2)), ms.sensor_position(m2, np.zeros(2)))


def test_camera_keeps_base_orientation_and_height():
    """In MuJoCo itself: the camera frame never turns and stays 1.6 m up, whatever the posture."""
    model = body_model()
    data = mujoco.MjData(model)
    cam = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, "eye")
    mats = []
    for m in np.random.default_rng(2).uniform(-1, 1, (20, 4)):
        data.qpos[:] = np.asarray(motor_to_qpos(jnp.asarray(m), jnp.zeros(2)))
        mujoco.mj_forward(model, data)
        mats.append(data.cam_xmat[cam].copy())
        np.testing.assert_allclose(data.cam_xpos[cam, 2], 1.6, atol=1e-9)
        np.testing.assert_allclose(data.cam_xpos[cam, :2], closed_form(m, 0), atol=1e-6)
    np.testing.assert_allclose(np.array(mats), np.broadcast_to(mats[0], (20, 9)), atol=1e-6)


@pytest.mark.slow
def test_batch_shapes_jit_and_vmap():
    m = jnp.zeros((3, 5, 4))
    assert ms.sensor_position(m, jnp.zeros(2)).shape == (3, 5, 2)
    assert jax.jit(ms.sensor_position)(m, jnp.ones((3, 5, 2))).shape == (3, 5, 2)
    out = jax.vmap(ms.sensor_position)(jnp.zeros((4, 4)), jnp.ones((4, 2)))
    np.testing.assert_allclose(out, np.tile([2.5, 1.0], (4, 1)), atol=1e-6)


@pytest.mark.parametrize(
    "m, base, match",
    [
        (np.zeros((2, 3)), np.zeros(2), "m"),
        (np.zeros((2, 5)), np.zeros(2), "m"),
        (np.zeros(4), np.zeros(3), "base_xy"),
        (np.full(4, 1.5), np.zeros(2), "m"),
        (np.full(4, np.nan), np.zeros(2), "m"),
    ],
)
def test_bad_input(m, base, match):
    with pytest.raises(ValueError, match=match):
        ms.sensor_position(m, base)


@pytest.mark.slow  # a subprocess that imports JAX and MuJoCo
def test_a_folder_named_warp_in_the_working_folder_leaves_mujoco_importable(tmp_path):
    """`python -m mjx_space.study warp --out warp`, resumed from the same folder, puts the study's output first on the
    import path: MuJoCo's optional `import warp` must not take that folder for NVIDIA Warp (it did, and every command
    failed on an AttributeError before it began)."""
    (tmp_path / "warp" / "room").mkdir(parents=True)
    code = "import mjx_space.body, mujoco.mjx, sys; print(sys.modules['warp'])"
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.strip().splitlines()[-1] == "None"
