"""Procedural rooms: fixed shapes, the objects' layout, textures, and the MJCF export."""

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest

import mjx_space as ms
from mjx_space.camera import FLOOR_ID, WALL_IDS, Hit, _albedo
from mjx_space.room import GRID, KINDS, N_SLOTS, SLOT_KIND, object_geom_name


def test_rooms_have_fixed_shapes_and_vmap():
    rooms = jax.vmap(ms.sample_room)(jax.random.split(jax.random.key(0), 7))
    assert rooms.centre.shape == (7, N_SLOTS, 3) and rooms.active.shape == (7, N_SLOTS)
    one = ms.sample_room(jax.random.split(jax.random.key(0), 7)[3])
    for a, b in zip(jax.tree.leaves(one), jax.tree.leaves(jax.tree.map(lambda x: x[3], rooms))):
        np.testing.assert_array_equal(a, b)


def test_sixteen_objects_one_per_cell_on_the_floor():
    for seed in range(20):
        r = jax.tree.map(np.asarray, ms.sample_room(jax.random.key(seed)))
        assert r.active.sum() == 16
        counts = np.bincount(SLOT_KIND[r.active], minlength=len(KINDS))
        assert counts.min() == 3 and counts.max() == 4
        xy = r.centre[r.active, :2]
        grid = np.asarray(GRID)
        cells = {(int(np.argmin(np.abs(grid - x))), int(np.argmin(np.abs(grid - y)))) for x, y in xy}
        assert len(cells) == 16
        assert np.all(np.abs(xy[:, None] - grid[None, :, None]).min(1) <= 0.3 + 1e-6)
        # every object rests on the floor: its lowest point is at z = 0
        low = {"box": r.size[:, 2], "sphere": r.size[:, 0], "cylinder": r.size[:, 1],
               "capsule": r.size[:, 0], "ellipsoid": r.size[:, 2]}
        bottoms = np.array([r.centre[i, 2] - low[KINDS[SLOT_KIND[i]]][i] for i in range(N_SLOTS)])
        np.testing.assert_allclose(bottoms, 0.0, atol=1e-6)


def test_colours_are_twelve_hues_and_shapes_are_even():
    kinds, hues = [], set()
    for seed in range(60):
        r = jax.tree.map(np.asarray, ms.sample_room(jax.random.key(seed)))
        kinds += list(SLOT_KIND[r.active])
        for c in r.colour[r.active]:
            assert np.isclose(c.max(), 0.9, atol=1e-5) and np.isclose(c.min(), 0.09, atol=1e-5)
            hues.add(tuple(np.round(c, 3)))
    assert len(hues) == 12
    frac = np.bincount(kinds) / len(kinds)
    np.testing.assert_allclose(frac, 0.2, atol=0.02)


def test_checker_floor_is_not_uniform():
    room = ms.sample_room(jax.random.key(3), textures="checker")
    room = room.replace(active=room.active & False)
    img = np.asarray(ms.render(room, np.zeros(2), resolution=32))
    floor = img[-8:].reshape(-1, 3)
    assert len({tuple(p) for p in floor}) > 4


def albedo_at(room, surface_id: int, points: np.ndarray) -> np.ndarray:
    """The surface colour (before lighting) of a floor or wall at world points (n, 3)."""
    n = len(points)
    zero = jnp.zeros(n)
    hit = Hit(zero, jnp.full(n, surface_id), tuple(jnp.asarray(points[:, i], jnp.float32) for i in range(3)),
              (zero, zero, zero + 1), (zero, zero, zero))
    return np.stack([np.asarray(c) for c in _albedo(room, hit)], -1)


def test_reference_floor_two_close_colours_and_checker_floor_jittered():
    rng = np.random.default_rng(0)
    pts = np.c_[rng.uniform(-3.5, 3.5, (4000, 2)), np.zeros(4000)]
    for seed in range(3):
        ref = albedo_at(ms.sample_room(jax.random.key(seed)), FLOOR_ID, pts)
        colours = np.unique(ref.round(6), axis=0)
        assert len(colours) == 2  # two tiles, no per-tile jitter
        brightness = colours.mean(1)
        assert abs(brightness[0] - brightness[1]) / brightness.max() < 0.1  # low contrast
        checker = albedo_at(ms.sample_room(jax.random.key(seed), textures="checker"), FLOOR_ID, pts)
        assert len(np.unique(checker.round(6), axis=0)) > 20
        b = np.unique(checker.mean(1).round(6))
        assert (b.max() - b.min()) / b.max() > 0.25


def test_reference_walls_have_a_circle_in_each_panel():
    """On a wall, the darker colour covers pi r^2 / (panel width x panel height), r = 0.3 x the smaller side."""
    rng = np.random.default_rng(1)
    for seed in range(3):
        room = ms.sample_room(jax.random.key(seed))
        whole = np.floor(3.5 / float(room.wall_panel)) * float(room.wall_panel)  # whole panels only
        pts = np.c_[np.full(20000, 3.5), rng.uniform(0, whole, 20000), rng.uniform(0, 2.0, 20000)]
        a = albedo_at(room, WALL_IDS[0], pts)
        dark = np.isclose(a, np.asarray(room.wall_colours[1]), atol=1e-6).all(1)
        assert np.all(dark | np.isclose(a, np.asarray(room.wall_colours[0]), atol=1e-6).all(1))
        w, h = float(room.wall_panel), 2.0 / 3
        expected = np.pi * (0.3 * min(w, h)) ** 2 / (w * h)
        np.testing.assert_allclose(dark.mean(), expected, atol=0.01)
        assert np.asarray(room.wall_colours).mean(1).max() < 0.35  # dark walls, as the reference's


def test_textures_change_only_the_look():
    """The same key gives the same objects whatever the textures."""
    a, b = ms.sample_room(jax.random.key(4)), ms.sample_room(jax.random.key(4), textures="checker")
    for field in ("active", "centre", "yaw", "size", "colour", "floor_tile", "wall_panel"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
    with pytest.raises(ValueError, match="textures"):
        ms.sample_room(jax.random.key(4), textures="marble")


def test_mjcf_loads_with_every_object():
    room = ms.sample_room(jax.random.key(5))
    model = mujoco.MjModel.from_xml_string(ms.room_to_mjcf(room))
    names = [model.geom(i).name for i in range(model.ngeom)]
    active = np.flatnonzero(np.asarray(room.active))
    assert sorted(n for n in names if n.startswith("object")) == sorted(object_geom_name(i) for i in active)
    assert {"floor", "wall_px", "wall_nx", "wall_py", "wall_ny"} <= set(names)
    types = {model.geom(object_geom_name(i)).type[0] for i in active}
    assert len(types) == 5
    assert model.nlight == 1 and model.light_type[0] == mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
