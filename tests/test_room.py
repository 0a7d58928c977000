"""Procedural rooms: fixed shapes, the objects' layout, the looks (colours, fine detail), and the MJCF export."""

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest

import mjx_space as ms
from mjx_space.camera import FLOOR_ID, WALL_IDS, Hit, _albedo
from mjx_space.room import GRID, KIND_SIZE, KINDS, N_SLOTS, SLOT_KIND
from mjx_space.room_mjcf import object_geom_name


@pytest.mark.slow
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
        low = {
            "box": r.size[:, 2],
            "sphere": r.size[:, 0],
            "cylinder": r.size[:, 1],
            "capsule": r.size[:, 0],
            "ellipsoid": r.size[:, 2],
        }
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


PLAIN_LOOK = ms.Style(look="plain", texture_detail=0.0)
CHECKER_LOOK = ms.Style(look="checker", texture_detail=0.0)


@pytest.mark.slow
def test_objects_drawn_with_replacement_count_as_binomials():
    """Each room's 16 kinds drawn uniformly: a kind's count is Binomial(16, 1/5) (mean 3.2, variance 2.56)."""
    rooms = jax.vmap(lambda k: ms.sample_room(k, ms.Style(objects="replacement")))(
        jax.random.split(jax.random.key(0), 400)
    )
    kind, active = np.asarray(rooms.kind), np.asarray(rooms.active)
    assert np.all(active.sum(1) == 16)
    counts = np.stack([((kind == k) & active).sum(1) for k in range(len(KINDS))], 1)
    np.testing.assert_allclose(counts.mean(0), 3.2, atol=0.3)  # standard error 0.08
    np.testing.assert_allclose(counts.var(0), 2.56, rtol=0.25)
    assert counts.max() >= 7 and counts.min() == 0  # more than the balanced rooms' 4, and none
    r = jax.tree.map(lambda x: np.asarray(x[0]), rooms)
    np.testing.assert_allclose(r.size, KIND_SIZE[r.kind])
    balanced = ms.sample_room(jax.random.key(5))
    np.testing.assert_array_equal(balanced.kind, SLOT_KIND)


@pytest.mark.slow
def test_checker_floor_is_not_uniform():
    room = ms.sample_room(jax.random.key(3), CHECKER_LOOK)
    room = room.replace(active=room.active & False)
    img = np.asarray(ms.render(room, np.zeros(2), resolution=32))
    floor = img[-8:].reshape(-1, 3)
    assert len({tuple(p) for p in floor}) > 4


def albedo_at(room, surface_id: int, points: np.ndarray) -> np.ndarray:
    """The surface colour (before lighting) of a floor or wall at world points (n, 3)."""
    n = len(points)
    zero = jnp.zeros(n)
    hit = Hit(
        zero,
        jnp.full(n, surface_id),
        tuple(jnp.asarray(points[:, i], jnp.float32) for i in range(3)),
        (zero, zero, zero + 1),
        (zero, zero, zero),
    )
    return np.stack([np.asarray(c) for c in _albedo(room, hit)], -1)


def floor_points(n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.c_[rng.uniform(-3.5, 3.5, (n, 2)), np.zeros(n)]


def test_plain_floor_two_close_colours_and_checker_floor_jittered():
    pts = floor_points(4000)
    for seed in range(3):
        plain = albedo_at(ms.sample_room(jax.random.key(seed), PLAIN_LOOK), FLOOR_ID, pts)
        colours = np.unique(plain.round(6), axis=0)
        assert len(colours) == 2  # two tiles, no per-tile jitter
        brightness = colours.mean(1)
        assert abs(brightness[0] - brightness[1]) / brightness.max() < 0.1  # low contrast
        checker = albedo_at(ms.sample_room(jax.random.key(seed), CHECKER_LOOK), FLOOR_ID, pts)
        assert len(np.unique(checker.round(6), axis=0)) > 20
        b = np.unique(checker.mean(1).round(6))
        assert (b.max() - b.min()) / b.max() > 0.25


def test_plain_walls_have_a_circle_in_each_panel():
    """On a wall, the darker colour covers pi r^2 / (panel width x panel height), r = 0.3 x the smaller side."""
    rng = np.random.default_rng(1)
    for seed in range(3):
        room = ms.sample_room(jax.random.key(seed), PLAIN_LOOK)
        whole = np.floor(3.5 / float(room.wall_panel)) * float(room.wall_panel)  # whole panels only
        pts = np.c_[np.full(20000, 3.5), rng.uniform(0, whole, 20000), rng.uniform(0, 2.0, 20000)]
        a = albedo_at(room, WALL_IDS[0], pts)
        dark = np.isclose(a, np.asarray(room.wall_colours[1]), atol=1e-6).all(1)
        assert np.all(dark | np.isclose(a, np.asarray(room.wall_colours[0]), atol=1e-6).all(1))
        w, h = float(room.wall_panel), 2.0 / 3
        expected = np.pi * (0.3 * min(w, h)) ** 2 / (w * h)
        np.testing.assert_allclose(dark.mean(), expected, atol=0.01)
        assert np.asarray(room.wall_colours).mean(1).max() < 0.35  # dark walls


@pytest.mark.slow
def test_reference_look_spans_the_reference_brightness_ranges():
    """Over 300 rooms: floor brightness (mean of R, G, B) within 0.09-0.86 and spread over it, walls within 0.30-0.72.

    The reference's textures (docs/reference.md): floor darker than the walls in 43% of rooms,
    median |floor - wall| 0.17. Uniform, independent draws over those ranges give 54% and 0.19
    (numpy, below); with 300 rooms a share's standard error is 0.03.
    """
    rooms = jax.vmap(ms.sample_room)(jax.random.split(jax.random.key(0), 300))
    floor, wall = np.asarray(rooms.floor_colours[:, 0]), np.asarray(rooms.wall_colours[:, 0])
    fb, wb = floor.mean(1), wall.mean(1)
    assert fb.min() >= 0.09 - 1e-6 and fb.max() <= 0.86 + 1e-6 and fb.min() < 0.15 and fb.max() > 0.78
    assert wb.min() >= 0.30 - 1e-6 and wb.max() <= 0.72 + 1e-6 and wb.min() < 0.34 and wb.max() > 0.68
    rng = np.random.default_rng(0)
    f, w = rng.uniform(0.09, 0.86, 100_000), rng.uniform(0.30, 0.72, 100_000)
    assert abs(np.mean(fb < wb) - np.mean(f < w)) < 0.1
    assert abs(np.median(np.abs(fb - wb)) - np.median(np.abs(f - w))) < 0.05
    hue_spread = np.ptp(floor, axis=1)  # saturation 0.2-0.7: tinted, never grey, never pure
    assert hue_spread.min() > 0.01 and np.mean(hue_spread > 0.1) > 0.5
    np.testing.assert_array_equal(rooms.floor_colours[:, 0], rooms.floor_colours[:, 1])  # one colour, no tiles


@pytest.mark.parametrize("surface, amplitude", [(FLOOR_ID, 0.14), (WALL_IDS[2], 0.25)])
def test_fine_detail_is_fixed_in_the_world_uniform_and_of_the_asked_amplitude(surface, amplitude):
    """The detail's gain is uniform in 1 +- amplitude per 2 cm cell: constant in a cell, independent between cells."""
    rng = np.random.default_rng(2)
    n = 20000
    i, k = rng.integers(-170, 170, n), rng.integers(1, 99, n)
    if surface == FLOOR_ID:  # points 0.3 of a cell into their cells; a step of one cell along x
        pts, step = np.c_[(i + 0.3) * 0.02, (k - 50 + 0.5) * 0.02, np.zeros(n)], np.array([0.02, 0.0, 0.0])
    else:  # the wall at y = +3.5: along x, up z
        pts, step = np.c_[(i + 0.5) * 0.02, np.full(n, 3.5), (k + 0.3) * 0.02], np.array([0.0, 0.0, 0.02])
    for detail in (1.0, 0.5):
        room = ms.sample_room(jax.random.key(4), ms.Style(texture_detail=detail))
        base = np.asarray(room.floor_colours[0] if surface == FLOOR_ID else room.wall_colours[0])
        gain = (albedo_at(room, surface, pts) / base).mean(1)
        a = amplitude * detail
        assert gain.min() >= 1 - a - 1e-4 and gain.max() <= 1 + a + 1e-4
        np.testing.assert_allclose(np.std(gain), a / np.sqrt(3), rtol=0.05)  # uniform: std = a / sqrt(3)
        same_cell = (albedo_at(room, surface, pts + step * 0.4) / base).mean(1)
        np.testing.assert_allclose(same_cell, gain, rtol=1e-5)
        next_cell = (albedo_at(room, surface, pts + step) / base).mean(1)
        assert abs(np.corrcoef(gain, next_cell)[0, 1]) < 0.05
    flat = ms.sample_room(jax.random.key(4), ms.Style(texture_detail=0.0))
    np.testing.assert_allclose(albedo_at(flat, surface, pts), np.broadcast_to(base, (n, 3)), rtol=1e-6)


def test_style_changes_only_the_look():
    """The same key gives the same objects whatever the style; bad styles are refused in one line."""
    a = ms.sample_room(jax.random.key(4))
    for style in (
        PLAIN_LOOK,
        CHECKER_LOOK,
        ms.Style(shading="phong"),
        ms.Style(texture_detail=2.0),
    ):  # objects: balanced
        b = ms.sample_room(jax.random.key(4), style)
        for field in ("active", "centre", "yaw", "size", "colour", "floor_tile", "wall_panel"):
            np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
    for bad, match in (
        (dict(look="marble"), "look"),
        (dict(shading="flat"), "shading"),
        (dict(objects="some"), "objects"),
        (dict(texture_detail=-1.0), "texture_detail"),
        (dict(texture_detail=5.0), "texture_detail"),
    ):
        with pytest.raises(ValueError, match=match):
            ms.Style(**bad)
    with pytest.raises(ValueError, match="style"):
        ms.sample_room(jax.random.key(4), "checker")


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
