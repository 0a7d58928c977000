"""Exploration modes: each mode's defining property, shared rooms, and the evaluation grid."""

import jax
import numpy as np
import pytest

import mjx_space as ms
from mjx_space.explore import MODES, explore, grid_positions, motor_grid


@pytest.fixture(scope="module")
def run():
    """Static with one base per room (the origin is the default; see the test of static_base below)."""
    return explore(jax.random.key(0), n_rooms=2, n_transitions=50, static_base="room")


@pytest.mark.slow
def test_shapes_and_types(run):
    rooms, data = run
    assert rooms.centre.shape[0] == 2
    assert data.m_t.shape == (3, 100, 4) and data.s_t.shape == (3, 100, 768)
    assert data.s_t.dtype == np.uint8
    assert np.all(np.abs(np.asarray(data.m_t)) <= 1)


@pytest.mark.slow
def test_static_base_one_hop_per_room(run):
    """Static: one base per room, within the hop's square, held for all the room's transitions, new in each room."""
    _, data = run
    i = MODES.index("static")
    b0, b1 = np.asarray(data.base_t[i]).reshape(2, 50, 2), np.asarray(data.base_tp1[i]).reshape(2, 50, 2)
    np.testing.assert_array_equal(b0, b1)
    np.testing.assert_array_equal(b0, np.broadcast_to(b0[:, :1], b0.shape))
    assert np.all(np.abs(b0) <= 1.5) and not np.allclose(b0[0, 0], b0[1, 0])


@pytest.mark.slow
def test_static_bases_spread_like_hops():
    """Over many rooms the static bases cover [-1.5, 1.5]^2 evenly (mean 0, variance 3^2 / 12)."""
    _, data = explore(
        jax.random.key(1), n_rooms=400, n_transitions=1, modes=("static",), resolution=1, static_base="room"
    )
    b = np.asarray(data.base_t[0])
    assert np.all(np.abs(b) <= 1.5)
    np.testing.assert_allclose(b.mean(0), 0, atol=0.2)
    np.testing.assert_allclose(b.var(0), 0.75, rtol=0.2)


@pytest.mark.slow
def test_static_base_origin_and_the_other_modes_unchanged(run):
    """static_base "origin" keeps the base at 0; nominal, dynamic, m and s of those modes don't depend on it."""
    _, data = run
    _, origin = explore(jax.random.key(0), n_rooms=2, n_transitions=50)  # the default: the origin
    i = MODES.index("static")
    assert np.all(np.asarray(origin.base_t[i]) == 0) and np.all(np.asarray(origin.base_tp1[i]) == 0)
    for mode in ("nominal", "dynamic"):
        j = MODES.index(mode)
        for field in ("m_t", "m_tp1", "base_t", "base_tp1", "s_t", "s_tp1"):
            np.testing.assert_array_equal(getattr(data, field)[j], getattr(origin, field)[j])
    np.testing.assert_array_equal(data.m_t[i], origin.m_t[i])


@pytest.mark.slow
def test_static_images_seen_from_the_room_base(run):
    """Static sensations are rendered from the room's base plus the egocentric sensor position."""
    rooms, data = run
    i = MODES.index("static")
    room = jax.tree.map(lambda x: x[1], rooms)
    eye = np.asarray(data.base_t[i][50:53]) + np.asarray(ms.sensor_position(data.m_t[i][50:53]))
    np.testing.assert_array_equal(np.asarray(ms.render(room, eye)).reshape(3, -1), np.asarray(data.s_t[i][50:53]))


@pytest.mark.slow
def test_rooms_with_objects_drawn_with_replacement_are_explored_one_by_one_to_the_same_images():
    """The sequential path (the camera branches on kinds) renders what ms.render renders, in every room and mode.

    But for a few values: the two programs fuse the same float arithmetic differently, so a colour
    on a rounding boundary, or a ray grazing an object's edge, may land on either side (3 of 3072 here).
    """
    style = ms.Style(objects="replacement")
    rooms, data = explore(jax.random.key(2), n_rooms=2, n_transitions=20, style=style)
    assert not rooms.kinds_fixed
    for mode in range(3):
        for r in range(2):
            room = jax.tree.map(lambda x: x[r], rooms)
            eye = np.asarray(data.base_t[mode][20 * r : 20 * r + 4]) + np.asarray(
                ms.sensor_position(data.m_t[mode][20 * r : 20 * r + 4])
            )
            ours = np.asarray(ms.render(room, eye)).reshape(4, -1).astype(int)
            diff = np.abs(ours - np.asarray(data.s_t[mode][20 * r : 20 * r + 4]).astype(int))
            assert np.mean(diff == 0) > 0.99


@pytest.mark.slow
def test_nominal_same_base_at_t_and_t1(run):
    _, data = run
    i = MODES.index("nominal")
    b0, b1 = np.asarray(data.base_t[i]), np.asarray(data.base_tp1[i])
    np.testing.assert_array_equal(b0, b1)
    assert np.all(np.abs(b0) <= 1.5) and b0.std() > 0.5


@pytest.mark.slow
def test_dynamic_independent_bases(run):
    _, data = run
    i = MODES.index("dynamic")
    b0, b1 = np.asarray(data.base_t[i]), np.asarray(data.base_tp1[i])
    assert np.all(b0 != b1)
    assert abs(np.corrcoef(b0[:, 0], b1[:, 0])[0, 1]) < 0.35


@pytest.mark.slow
def test_sensations_are_renders_of_the_true_positions(run):
    rooms, data = run
    room = jax.tree.map(lambda x: x[1], rooms)
    for mode in range(3):
        eyes = np.asarray(data.p_tp1[mode, 50:55] + data.base_tp1[mode, 50:55])
        np.testing.assert_array_equal(np.asarray(ms.render(room, eyes)).reshape(5, -1), data.s_tp1[mode, 50:55])
        np.testing.assert_allclose(data.p_t[mode], ms.sensor_position(data.m_t[mode]), atol=1e-6)


@pytest.mark.slow
def test_modes_share_rooms_and_motor_draws():
    rooms, data = explore(jax.random.key(0), n_rooms=2, n_transitions=50, modes=("dynamic",))
    rooms3, data3 = explore(jax.random.key(0), n_rooms=2, n_transitions=50)
    np.testing.assert_array_equal(rooms.centre, rooms3.centre)
    np.testing.assert_array_equal(data.m_t[0], data3.m_t[2])
    np.testing.assert_array_equal(data3.m_t[0], data3.m_t[1])


@pytest.mark.slow
def test_seeds_matter():
    """(The sizes of the other tests' explorations at the origin, so that the suite compiles their program once.)"""
    _, a = explore(jax.random.key(1), n_rooms=2, n_transitions=50)
    _, b = explore(jax.random.key(2), n_rooms=2, n_transitions=50)
    assert not np.array_equal(a.s_t, b.s_t)


@pytest.mark.slow
def test_grid():
    m, p = grid_positions()
    assert m.shape == (2401, 4)
    assert len(np.unique(np.round(np.asarray(m), 6), axis=0)) == 2401
    assert len(np.unique(np.round(np.asarray(p), 4), axis=0)) == 37
    assert motor_grid(3).shape == (81, 4)


def test_bad_arguments():
    with pytest.raises(ValueError, match="mode"):
        explore(jax.random.key(0), 1, 10, modes=("wandering",))
    with pytest.raises(ValueError, match="n_transitions"):
        explore(jax.random.key(0), 1, 0)
    with pytest.raises(ValueError, match="n_rooms"):
        explore(jax.random.key(0), -1, 10)
