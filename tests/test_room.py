"""Procedural rooms: fixed shapes, the objects' layout, textures, and the MJCF export."""

import jax
import mujoco
import numpy as np

import mjx_space as ms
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


def test_floor_is_not_uniform():
    room = ms.sample_room(jax.random.key(3))
    room = room.replace(active=room.active & False)
    img = np.asarray(ms.render(room, np.zeros(2), resolution=32))
    floor = img[-8:].reshape(-1, 3)
    assert len({tuple(p) for p in floor}) > 4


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
