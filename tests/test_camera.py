"""The ray caster against MuJoCo's own renderer, the camera's conventions, and bad input."""

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest

import mjx_space as ms
from mjx_space.body import PITCH
from mjx_space.camera import FLOOR_ID, SKY_ID, WALL_IDS
from mjx_space.room import N_SLOTS
from mjx_space.room_mjcf import object_geom_name

RES = 32
N_ROOMS = 8
POSES_PER_ROOM = 6


def mujoco_views(room, eyes, res=RES, yaws=None, znear=None):
    """Depth along each ray and segmentation from MuJoCo's renderer, camera `eye` moved to each pose ((x, y) or (x, y,
    z)), turned by yaw; znear (metres) moves MuJoCo's near clipping plane (by default 1% of the model's extent)."""
    model = mujoco.MjModel.from_xml_string(ms.room_to_mjcf(room))
    if znear is not None:
        model.vis.map.znear = znear / model.stat.extent
    data = mujoco.MjData(model)
    cam = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, "eye")
    renderer = mujoco.Renderer(model, res, res)
    depths, segs = [], []
    q0 = model.cam_quat[cam].copy()
    for i, eye in enumerate(eyes):
        model.cam_pos[cam, : len(eye)] = eye
        if yaws is not None:
            mujoco.mju_mulQuat(model.cam_quat[cam], np.array([np.cos(yaws[i] / 2), 0, 0, np.sin(yaws[i] / 2)]), q0)
        mujoco.mj_forward(model, data)
        renderer.update_scene(data, camera="eye")
        renderer.enable_depth_rendering()
        depths.append(renderer.render().copy())
        renderer.disable_depth_rendering()
        renderer.enable_segmentation_rendering()
        segs.append(renderer.render()[..., 0].copy())
        renderer.disable_segmentation_rendering()
    renderer.close()
    # MuJoCo's depth is along the optical axis; ours is along each ray.
    c = ((np.arange(res) + 0.5) / res * 2 - 1) * np.tan(np.deg2rad(70) / 2)
    u, v = np.meshgrid(c, -c)
    cos = 1.0 / np.sqrt(1 + u**2 + v**2)
    names = {model.geom(g).name: g for g in range(model.ngeom)}
    return np.stack(depths) / cos, np.stack(segs), names


def our_ids_as_geoms(ids, names):
    """Map our hit ids to MuJoCo geom ids."""
    table = np.full(SKY_ID + 1, -1)
    for slot in range(N_SLOTS):
        table[slot] = names.get(object_geom_name(slot), -2)
    table[FLOOR_ID] = names["floor"]
    for w, name in zip(WALL_IDS, ("wall_px", "wall_nx", "wall_py", "wall_ny")):
        table[w] = names[name]
    return table[ids]


@pytest.fixture(scope="module")
def comparisons():
    key = jax.random.key(123)
    out = []
    for _ in range(N_ROOMS):
        k_room, k_eye, key = jax.random.split(key, 3)
        room = ms.sample_room(k_room)
        eyes = np.asarray(jax.random.uniform(k_eye, (POSES_PER_ROOM, 2), minval=-3.0, maxval=3.0))
        ours_t = np.asarray(ms.render_depth(room, eyes, resolution=RES))
        ours_id = np.asarray(ms.render_ids(room, eyes, resolution=RES))
        theirs_t, theirs_seg, names = mujoco_views(room, eyes)
        out.append((ours_t, ours_id, theirs_t, theirs_seg, names))
    return out


def test_depth_agrees_with_mujoco(comparisons):
    rel = np.concatenate([np.abs(o - t).ravel() / t.ravel() for o, _, t, _, _ in comparisons])
    assert np.mean(rel < 0.02) >= 0.9998, f"only {np.mean(rel < 0.02):.5f} of pixels within 2%"  # docs/world.md


def test_depth_agrees_per_pose(comparisons):
    for ours_t, _, theirs_t, _, _ in comparisons:
        rel = np.abs(ours_t - theirs_t) / theirs_t
        assert np.all(np.mean(rel < 0.02, axis=(1, 2)) >= 0.99)


def test_segmentation_agrees_with_mujoco(comparisons):
    agree = np.concatenate([(our_ids_as_geoms(ids, names) == seg).ravel() for _, ids, _, seg, names in comparisons])
    assert agree.mean() >= 0.9998, f"segmentation agrees on {agree.mean():.5f} of pixels"  # docs/world.md


def test_every_object_kind_is_seen_and_matches(comparisons):
    from mjx_space.room import SLOT_KIND

    seen = set()
    for _, ids, _, seg, names in comparisons:
        mapped = our_ids_as_geoms(ids, names)
        for slot in np.unique(ids[ids < N_SLOTS]):
            mask = ids == slot
            assert np.mean(seg[mask] == mapped[mask]) > 0.8
            seen.add(int(SLOT_KIND[slot]))  # balanced rooms: the slot says the kind
    assert seen == {0, 1, 2, 3, 4}


@pytest.mark.slow
def test_objects_drawn_with_replacement_agree_with_mujoco():
    """Rooms whose 16 shapes are drawn with replacement: the branching camera against MuJoCo's renderer."""
    key = jax.random.key(11)
    rel, agree = [], []
    for _ in range(3):
        k_room, k_eye, key = jax.random.split(key, 3)
        room = ms.sample_room(k_room, ms.Style(objects="replacement"))
        eyes = np.asarray(jax.random.uniform(k_eye, (POSES_PER_ROOM, 2), minval=-3.0, maxval=3.0))
        theirs_t, theirs_seg, names = mujoco_views(room, eyes)
        ours_t = np.asarray(ms.render_depth(room, eyes, resolution=RES))
        ours_id = np.asarray(ms.render_ids(room, eyes, resolution=RES))
        rel.append((np.abs(ours_t - theirs_t) / theirs_t).ravel())
        agree.append((our_ids_as_geoms(ours_id, names) == theirs_seg).ravel())
    assert np.mean(np.concatenate(rel) < 0.02) >= 0.999
    assert np.concatenate(agree).mean() >= 0.998
    batched = jax.vmap(lambda r: ms.render(r, jnp.asarray(eyes)))(jax.tree.map(lambda x: x[None], room))
    np.testing.assert_array_equal(batched[0], ms.render(room, eyes))  # under vmap every branch is computed: same images


@pytest.mark.slow
def test_turned_camera_agrees_with_mujoco():
    """Eyes with yaws: depth and segmentation against MuJoCo's camera turned by the same yaw about z."""
    key = jax.random.key(7)
    rel, agree = [], []
    for _ in range(3):
        k_room, k_eye, k_yaw, key = jax.random.split(key, 4)
        room = ms.sample_room(k_room)
        eyes = np.asarray(jax.random.uniform(k_eye, (POSES_PER_ROOM, 2), minval=-3.0, maxval=3.0))
        yaws = np.asarray(jax.random.uniform(k_yaw, (POSES_PER_ROOM,), minval=-np.pi, maxval=np.pi))
        theirs_t, theirs_seg, names = mujoco_views(room, eyes, yaws=yaws)
        ours_t = np.asarray(ms.render_depth(room, eyes, resolution=RES, yaw=yaws))
        ours_id = np.asarray(ms.render_ids(room, eyes, resolution=RES, yaw=yaws))
        rel.append((np.abs(ours_t - theirs_t) / theirs_t).ravel())
        agree.append((our_ids_as_geoms(ours_id, names) == theirs_seg).ravel())
    assert np.mean(np.concatenate(rel) < 0.02) >= 0.999
    assert np.concatenate(agree).mean() >= 0.998
    room = ms.sample_room(jax.random.key(3))
    eyes = np.array([[0.5, -0.5], [1.0, 1.0]])
    np.testing.assert_array_equal(ms.render(room, eyes, yaw=np.zeros(2)), ms.render(room, eyes))
    with pytest.raises(ValueError, match="yaw"):
        ms.render(room, eyes, yaw=np.zeros(3))


@pytest.mark.slow
def test_image_orientation_rows_and_columns():
    """Row 0 is the top (walls, far away), the last row the floor near the agent; column 0 is +y."""
    room = ms.sample_room(jax.random.key(0))
    room = room.replace(active=jnp.zeros_like(room.active))  # an empty room
    depth = np.asarray(ms.render_depth(room, np.zeros(2), resolution=16))
    ids = np.asarray(ms.render_ids(room, np.zeros(2), resolution=16))
    assert depth[0].mean() > depth[-1].mean()
    np.testing.assert_allclose(
        depth[-1, 8], 1.6 / np.sin(PITCH + np.arctan(np.tan(np.deg2rad(35)) * 15 / 16)), rtol=0.02
    )
    assert np.all(ids[-1] == FLOOR_ID)
    # A sphere on the agent's left (+y) shows in the left half of the image.
    room = room.replace(active=room.active.at[4].set(True), centre=room.centre.at[4].set(jnp.array([2.0, 1.0, 0.45])))
    ids = np.asarray(ms.render_ids(room, np.zeros(2), resolution=16))
    cols = np.nonzero(ids == 4)[1]
    assert cols.size > 0 and cols.mean() < 8


@pytest.mark.slow
def test_render_batches_and_vmaps_over_rooms():
    rooms = jax.vmap(ms.sample_room)(jax.random.split(jax.random.key(1), 3))
    eyes = jnp.array([[[0.0, 0.0], [1.0, -1.0]]] * 3)
    imgs = jax.jit(jax.vmap(lambda r, e: ms.render(r, e)))(rooms, eyes)
    assert imgs.shape == (3, 2, 16, 16, 3) and imgs.dtype == jnp.uint8
    one = ms.render(jax.tree.map(lambda x: x[2], rooms), eyes[2])
    np.testing.assert_array_equal(imgs[2], one)
    assert ms.render(jax.tree.map(lambda x: x[0], rooms), np.zeros((4, 5, 2)), resolution=8).shape == (4, 5, 8, 8, 3)


@pytest.mark.slow
def test_shadows_darken_and_light_matters():
    room = ms.sample_room(jax.random.key(2))
    eyes = np.random.default_rng(0).uniform(-3, 3, (64, 2))
    lit = np.asarray(ms.render(room, eyes, shadows=False)).astype(int)
    shadowed = np.asarray(ms.render(room, eyes)).astype(int)
    assert np.all(shadowed <= lit + 1) and np.mean(shadowed < lit - 5) > 0.01


def _room_with_one_box(style):
    """An empty room but for one box at (2, 0) in the agent's view, floor and walls without fine detail."""
    room = ms.sample_room(jax.random.key(2), style)
    active = jnp.zeros_like(room.active).at[0].set(True)
    return room.replace(active=active, centre=room.centre.at[0].set(jnp.array([2.0, 0.0, 0.425])))


@pytest.mark.slow
def test_reference_shading_is_the_closed_form():
    """Floor pixels: albedo x (0.6 + v (0.35 l_z + 0.05 l_z^2)), v = 1 lit, 0.8 in the box's shadow; the same from every
    view."""
    room = _room_with_one_box(ms.Style(texture_detail=0.0))
    eyes = np.array([[0.0, 0.0], [-0.5, 0.7], [0.3, -1.0]])
    img = np.asarray(ms.render(room, eyes, resolution=32)).astype(float)
    unshadowed = np.asarray(ms.render(room, eyes, resolution=32, shadows=False)).astype(float)
    floor = np.asarray(ms.render_ids(room, eyes, resolution=32)) == FLOOR_ID
    l_z = 1.0 / np.linalg.norm([-0.5, -0.4, 1.0])
    albedo = np.asarray(room.floor_colours[0], float)
    lit = np.round(255 * albedo * (0.6 + 0.35 * l_z + 0.05 * l_z**2))
    dark = np.round(255 * albedo * (0.6 + 0.8 * (0.35 * l_z + 0.05 * l_z**2)))
    is_lit = np.all(np.abs(img[floor] - lit) <= 1, axis=1)
    is_dark = np.all(np.abs(img[floor] - dark) <= 1, axis=1)
    assert np.all(is_lit | is_dark)
    shadowed = np.any(img[floor] != unshadowed[floor], axis=1)
    assert 0.01 < shadowed.mean() < 0.5 and np.all(is_dark[shadowed])
    assert np.all(np.abs(unshadowed[floor] - lit) <= 1)  # view-independent: one colour for the whole floor


@pytest.mark.slow
def test_phong_shading_keeps_only_ambient_in_shadow_and_depends_on_the_view():
    room = _room_with_one_box(ms.Style(texture_detail=0.0, shading="phong"))
    eyes = np.array([[0.0, 0.0], [-0.5, 0.7]])
    img = np.asarray(ms.render(room, eyes, resolution=32)).astype(float)
    unshadowed = np.asarray(ms.render(room, eyes, resolution=32, shadows=False)).astype(float)
    floor = np.asarray(ms.render_ids(room, eyes, resolution=32)) == FLOOR_ID
    shadowed = np.any(img[floor] != unshadowed[floor], axis=1)
    ambient = np.round(255 * 0.6 * np.asarray(room.floor_colours[0], float))
    assert shadowed.mean() > 0.01 and np.all(np.abs(img[floor][shadowed] - ambient) <= 1)
    from mjx_space.camera import agent_dirs

    light = np.array([-0.5, -0.4, 1.0]) / np.linalg.norm([-0.5, -0.4, 1.0])
    h = light - agent_dirs(32).reshape(32, 32, 3).astype(float)  # Blinn-Phong's half vector, per ray
    n_h = h[..., 2] / np.linalg.norm(h, axis=-1)
    expected = 255 * (np.asarray(room.floor_colours[0], float) * (0.6 + 0.35 * light[2]) + 0.05 * n_h[..., None] ** 32)
    expected = np.round(np.broadcast_to(expected, unshadowed.shape))
    assert np.all(np.abs(unshadowed[floor] - expected[floor]) <= 1)
    assert len(np.unique(unshadowed[floor], axis=0)) > 1  # the specular highlight depends on the view


@pytest.mark.slow
@pytest.mark.parametrize("z", [1.0, 1.45, 1.95])
def test_eyes_at_any_height_agree_with_mujoco(z):
    """A SensorPose with heights between the objects' tops (0.9 m) and the walls' (2 m): depth and segmentation against
    MuJoCo's camera at the same height, with the thresholds of the eyes at 1.6 m. An eye 10 cm above an object sees its
    top closer than MuJoCo's default near plane (15 cm here: 1% of the model's extent), so MuJoCo's is moved to 1 cm."""
    key = jax.random.key(int(z * 100))
    rel, agree = [], []
    for _ in range(2):
        k_room, k_eye, key = jax.random.split(key, 3)
        room = ms.sample_room(k_room)
        xy = np.asarray(jax.random.uniform(k_eye, (POSES_PER_ROOM, 2), minval=-3.0, maxval=3.0))
        pose = ms.SensorPose(xy, np.full(POSES_PER_ROOM, z))
        theirs_t, theirs_seg, names = mujoco_views(
            room, np.concatenate([xy, np.full((POSES_PER_ROOM, 1), z)], 1), znear=0.01
        )
        ours_t = np.asarray(ms.render_depth(room, pose, resolution=RES))
        ours_id = np.asarray(ms.render_ids(room, pose, resolution=RES))
        rel.append((np.abs(ours_t - theirs_t) / theirs_t).ravel())
        agree.append((our_ids_as_geoms(ours_id, names) == theirs_seg).ravel())
    assert np.mean(np.concatenate(rel) < 0.02) >= 0.999
    assert np.concatenate(agree).mean() >= 0.998


@pytest.mark.slow
def test_a_pose_without_heights_is_the_planar_eye():
    """SensorPose(xy) is the eye at 1.6 m, bit for bit; its heights at 1.6 m give the same pictures."""
    room = ms.sample_room(jax.random.key(3))
    xy = np.array([[0.5, -0.5], [1.0, 1.0], [-2.0, 0.3]], np.float32)
    flat = ms.render(room, xy)
    np.testing.assert_array_equal(ms.render(room, ms.SensorPose(xy)), flat)
    np.testing.assert_array_equal(ms.render(room, ms.SensorPose(xy, np.full(3, 1.6, np.float32))), flat)
    assert not np.array_equal(ms.render(room, ms.SensorPose(xy, np.full(3, 1.2, np.float32))), flat)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(eye=np.zeros((3, 3))), "eye_xy"),
        (dict(eye=np.array([[4.0, 0.0]])), "eye_xy"),
        (dict(eye=np.array([[np.nan, 0.0]])), "eye_xy"),
        (dict(eye=np.zeros(2), resolution=0), "resolution"),
        (dict(eye=np.zeros(2), resolution=-3), "resolution"),
        (dict(eye=np.zeros(2), resolution=2.5), "resolution"),
        (dict(eye=ms.SensorPose(np.zeros((2, 2)), np.array([1.0, 2.5]))), "z"),
        (dict(eye=ms.SensorPose(np.zeros((2, 2)), np.array([1.0, 1.2, 1.3]))), "z"),
        (dict(eye=ms.SensorPose(np.zeros((2, 2))), yaw=np.zeros(2)), "yaw"),
    ],
)
def test_bad_input_raises_value_error(kwargs, match):
    room = ms.sample_room(jax.random.key(0))
    for fn in (ms.render, ms.render_depth, ms.render_ids):
        with pytest.raises(ValueError, match=match):
            fn(room, **kwargs)


@pytest.mark.slow
def test_batched_room_is_rejected():
    rooms = jax.vmap(ms.sample_room)(jax.random.split(jax.random.key(1), 2))
    with pytest.raises(ValueError, match="room"):
        ms.render(rooms, np.zeros(2))
