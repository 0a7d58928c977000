"""The robustness study's knobs: n-joint arms, distractors, a turning camera and the ether, against independent
computations."""

import json

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest

import mjx_space as ms
from mjx_space.body import Body, body_model, motor_features, motor_to_qpos, sensor_pose
from mjx_space.ether import sample_ether, sense
from mjx_space.explore import explore, grid_poses, motor_grid
from mjx_space.results import load_embedding
from mjx_space.sweep import main


def closed_form(m, n_joints):
    """Segment k (of 1.5 / n_joints m) points along theta_1 + ... + theta_k, theta_i = pi m_i."""
    angles = np.cumsum(np.pi * np.asarray(m, np.float64)[..., :n_joints], axis=-1)
    seg = 1.5 / n_joints
    return np.stack([seg * np.cos(angles).sum(-1), seg * np.sin(angles).sum(-1)], -1), angles[..., -1]


def mujoco_camera(body, m):
    """The camera's position and its forward heading from MuJoCo itself (C, not MJX)."""
    model = body_model(body)
    data = mujoco.MjData(model)
    cam = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, "eye")
    pos, heading = [], []
    for mi in m:
        data.qpos[:] = np.asarray(motor_to_qpos(jnp.asarray(mi), jnp.zeros(2), body))
        mujoco.mj_forward(model, data)
        forward = -data.cam_xmat[cam].reshape(3, 3)[:, 2]  # cameras look along their -z
        pos.append(data.cam_xpos[cam].copy())
        heading.append(np.arctan2(forward[1], forward[0]))
    return np.array(pos), np.array(heading)


def wrap(a):
    return np.angle(np.exp(1j * np.asarray(a)))


@pytest.mark.slow
@pytest.mark.parametrize("n_joints", [1, 2, 5])
def test_n_joint_arms_follow_the_closed_form_and_keep_the_reach(n_joints):
    body = Body(n_joints=n_joints)
    m = np.random.default_rng(n_joints).uniform(-1, 1, (300, body.n_motors))
    want, _ = closed_form(m, n_joints)
    np.testing.assert_allclose(ms.sensor_position(m, np.zeros(2), body), want, atol=3e-5)
    np.testing.assert_allclose(ms.sensor_position(np.zeros(body.n_motors), np.zeros(2), body), [1.5, 0.0], atol=1e-6)
    pos, heading = mujoco_camera(body, m[:20])
    np.testing.assert_allclose(pos[:, :2], want[:20], atol=1e-6)
    np.testing.assert_allclose(pos[:, 2], 1.6, atol=1e-9)
    np.testing.assert_allclose(wrap(heading), 0.0, atol=1e-6)  # the compensating wrist keeps yaw 0


@pytest.mark.slow
def test_distractors_change_no_position_and_no_sensation():
    body = Body(n_joints=3, n_distractors=3)
    rng = np.random.default_rng(0)
    m = rng.uniform(-1, 1, (200, 6))
    m2 = m.copy()
    m2[:, 3:] = rng.uniform(-1, 1, (200, 3))
    np.testing.assert_array_equal(ms.sensor_position(m, np.zeros(2), body), ms.sensor_position(m2, np.zeros(2), body))
    np.testing.assert_allclose(ms.sensor_position(m, np.zeros(2), body), closed_form(m, 3)[0], atol=3e-5)
    assert motor_features(jnp.asarray(m), "reference", body).shape == (200, 7)
    assert motor_grid(3, body.n_motors).shape == (3**6, 6)


@pytest.mark.slow
def test_a_motor_driven_wrist_turns_the_camera_as_mujoco_says():
    body = Body(camera_yaw="motor")
    assert body.n_motors == 5
    m = np.random.default_rng(1).uniform(-1, 1, (200, 5))
    xy, arm = closed_form(m, 3)
    yaw = arm + np.pi * m[:, 3]  # the sum of all joint angles, the wrist's included
    pose = np.asarray(sensor_pose(m, np.zeros(2), body))
    np.testing.assert_allclose(pose[:, :2], xy, atol=3e-5)
    np.testing.assert_allclose(wrap(pose[:, 2] - yaw), 0.0, atol=2e-5)
    pos, heading = mujoco_camera(body, m[:20])
    np.testing.assert_allclose(wrap(heading - yaw[:20]), 0.0, atol=1e-6)
    np.testing.assert_allclose(pos[:, :2], xy[:20], atol=1e-6)
    # The fixed camera's pose has yaw 0 whatever the arm does.
    np.testing.assert_allclose(sensor_pose(m[:, [0, 1, 2, 4]], np.zeros(2)).T[2], 0.0, atol=1e-6)


@pytest.mark.slow
def test_exploring_with_a_turning_camera_renders_from_the_turned_pose():
    body = Body(camera_yaw="motor")
    rooms, data = explore(jax.random.key(3), n_rooms=2, n_transitions=40, body=body, static_base="room")
    i_nom, i_stat, i_dyn = range(3)
    np.testing.assert_array_equal(data.turn_t[i_nom], data.turn_tp1[i_nom])
    assert np.all(data.turn_t[i_dyn] != data.turn_tp1[i_dyn])
    for r in range(2):  # static with a base per room: one turn per room, different between rooms
        assert np.unique(np.asarray(data.turn_t[i_stat, 40 * r : 40 * (r + 1)])).size == 1
    assert data.turn_t[i_stat, 0] != data.turn_t[i_stat, 40]
    _, at_origin = explore(jax.random.key(3), n_rooms=2, n_transitions=40, body=body)
    assert np.all(np.asarray(at_origin.turn_t[i_stat]) == 0) and np.all(np.asarray(at_origin.base_t[i_stat]) == 0)
    assert np.std(np.asarray(data.turn_t[i_nom])) > 1.0  # uniform over the circle: std pi / sqrt(3)
    room = jax.tree.map(lambda x: x[0], rooms)
    for mode in range(3):
        t, p, b, yaw = (
            np.asarray(x[mode, :5], np.float64) for x in (data.turn_tp1, data.p_tp1, data.base_tp1, data.yaw_tp1)
        )
        eye = b + np.stack([np.cos(t) * p[:, 0] - np.sin(t) * p[:, 1], np.sin(t) * p[:, 0] + np.cos(t) * p[:, 1]], -1)
        img = ms.render(room, eye.astype(np.float32), yaw=(t + yaw).astype(np.float32))
        assert np.mean(np.asarray(img).reshape(5, -1) == np.asarray(data.s_tp1[mode, :5])) > 0.99
        np.testing.assert_allclose(
            wrap(data.yaw_t[mode] - np.asarray(sensor_pose(data.m_t[mode], np.zeros(2), body))[:, 2]), 0, atol=1e-6
        )
    _, fixed = explore(jax.random.key(3), n_rooms=2, n_transitions=50)  # test_explore's program: compiled once
    assert not np.any(np.asarray(fixed.turn_t)) and not np.any(np.asarray(fixed.yaw_tp1))
    _, still = explore(jax.random.key(3), n_rooms=2, n_transitions=40, body=body, turn_base=False)
    assert not np.any(np.asarray(still.turn_t)) and not np.any(np.asarray(still.turn_tp1))
    np.testing.assert_array_equal(still.yaw_t, data.yaw_t)  # the same motor draws: only the base's turns are gone


@pytest.mark.slow
def test_ether_is_smooth_differs_between_rooms_and_sees_the_turn():
    e1, e2 = sample_ether(jax.random.key(0)), sample_ether(jax.random.key(1))
    rng = np.random.default_rng(0)
    x = rng.uniform(-2.5, 2.5, (400, 2)).astype(np.float32)
    direction = rng.normal(size=(400, 2)).astype(np.float32)
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    s = lambda e, xy, yaw=None: np.asarray(sense(e, xy, yaw), float)
    near = np.abs(s(e1, x) - s(e1, x + 0.01 * direction)).mean()
    far = np.abs(s(e1, x) - s(e1, x + 2.0 * direction)).mean()
    other_room = np.abs(s(e1, x) - s(e2, x)).mean()
    assert near < 0.05 * far and other_room > 0.8 * far
    turned = np.abs(s(e1, x, np.full(400, np.pi)) - s(e1, x)).mean()
    assert turned > 0.5 * far
    assert s(e1, x).shape == (400, 16, 16, 3) and 20 < s(e1, x).std() < 80
    rooms, data = explore(jax.random.key(4), n_rooms=2, n_transitions=16, world="ether")
    field = jax.tree.map(lambda a: a[1], rooms)
    eye = np.asarray(data.p_t[2, 16:] + data.base_t[2, 16:])
    w, b, a = (np.asarray(v, np.float64) for v in (field.w, field.b, field.a))
    pose = np.concatenate([eye, np.tile([0.5, 0.0], (16, 1))], 1)  # yaw 0 on a circle of 0.5 m
    want = 127.5 * (1 + np.tanh(0.5 * np.cos(pose @ w.T + b) @ a))
    np.testing.assert_allclose(np.asarray(data.s_t[2, 16:], float), want, atol=1.0)


@pytest.mark.slow
def test_a_sweep_with_every_new_knob_reports_the_pose_metric(tmp_path):
    """A turning camera on a 2-joint arm in the ether: the sweep runs and reports D against the configuration too."""
    out = tmp_path / "o"
    code = main(
        [
            "--experiment",
            "smoke",
            "--out",
            str(out),
            "--no-progress",
            "--set",
            "camera_yaw=motor",
            "world=ether",
            "n_joints=2",
            "n_distractors=2",
            "grid_n=3",
            "n_runs=2",
        ]
    )
    assert code == 0
    res = json.loads((out / "results.json").read_text())
    assert all("D0_pose" in r and "D10_pose" in r for r in res["runs"])
    assert any(t["measure"] == "D0_pose" for t in res["tests"])
    assert all(
        0 <= r["r2_position"] <= r["r2_pose"] + 1e-5 <= 1 + 1e-5 for r in res["runs"]
    )  # more regressors explain no less
    assert (out / "embedding_yaw.png").stat().st_size > 10_000
    m, pose = grid_poses(3, Body(n_joints=2, n_distractors=2, camera_yaw="motor"))
    emb = load_embedding(out / "embedding_run0.npz")
    np.testing.assert_allclose(emb["m"], m)
    np.testing.assert_allclose(emb["p"], pose[:, :2], atol=1e-6)
    np.testing.assert_allclose(emb["yaw"], pose[:, 2], atol=1e-6)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(n_joints=0), "n_joints"),
        (dict(n_distractors=-1), "n_distractors"),
        (dict(camera_yaw="free"), "camera_yaw"),
    ],
)
def test_bad_bodies_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Body(**kwargs)
    with pytest.raises(ValueError, match="m"):
        ms.sensor_position(np.zeros(4), np.zeros(2), Body(camera_yaw="motor"))  # 5 motors expected
