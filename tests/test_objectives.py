"""The controls' objectives on toy runs: each changes the one thing it names and keeps the rest of the paired run."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from test_train import synthetic

from mjx_space import precheck
from mjx_space.body import DEFAULT, Body, sensor_position
from mjx_space.choices import ConfigError
from mjx_space.config import make_config
from mjx_space.emergence import chance_d0
from mjx_space.explore import grid_poses, motor_grid, rooms_of, views
from mjx_space.objectives import SensoryAutoencoder, shuffle_targets
from mjx_space.plugins import listing, names
from mjx_space.run import run_key
from mjx_space.train import make_train, network_params
from mjx_space.types import Exploration

TOY = dict(
    n_runs=1,
    n_rooms=2,
    n_transitions=128,
    n_epochs=2,
    batch_size=64,
    modes=["nominal", "static"],
    resolution=4,
    grid_n=4,
    chunk_epochs=1,
)


def toy(objective: str):
    return make_train(make_config(TOY | {"objective": objective}))


def leaves_equal(a, b) -> bool:
    return all(np.array_equal(x, y) for x, y in zip(jax.tree.leaves(a), jax.tree.leaves(b), strict=True))


def test_every_control_is_listed_with_its_doc():
    out = listing()
    for name in ("predict", "untrained", "shuffled", "motor_autoencoder", "no_context", "sensory_autoencoder"):
        assert name in names("objective")
        line = next(x for x in out.splitlines() if x.strip().startswith(name))
        assert len(line.split(None, 1)[1]) > 20, line


def test_unknown_objective_is_refused():
    with pytest.raises(Exception, match="no objective named 'predicts'"):
        make_config(TOY | {"objective": "predicts"})


@pytest.mark.slow
def test_untrained_keeps_the_paired_runs_initial_weights():
    key = jax.random.key(3)
    t, p = toy("untrained"), toy("predict")
    start = t.start(key)
    assert leaves_equal(start.params, p.start(key).params)
    data = t.data(key)
    state, losses = jax.vmap(t.chunk, in_axes=(0, 0, None))(start, data, 2)
    assert leaves_equal(state.params, start.params)
    assert np.all(np.asarray(state.epoch) == 2)
    # the loss recorded is the prediction's error of the untouched network on the epoch's first batch
    idx = t.parts.batches(jax.tree.map(lambda x: x[0], start))[0]
    first = jax.tree.map(lambda x: x[0], data)
    b = t.parts.batch(first, idx, None)
    pred = p.parts.model.apply(jax.tree.map(lambda x: x[0], start.params), *b[:3])
    expected = np.mean((np.asarray(pred) - np.asarray(b[3])) ** 2)
    assert float(np.asarray(losses)[0, 0]) == pytest.approx(float(expected), rel=1e-5)


@pytest.mark.slow
def test_shuffled_permutes_the_targets_within_each_room_once_per_run():
    key = jax.random.key(5)
    plain, shuffled = toy("predict").data(key), toy("shuffled").data(key)
    again = toy("shuffled").data(key)
    assert np.array_equal(shuffled.s_tp1, again.s_tp1)  # drawn from the run's key: the same for every epoch
    for f in ("m_t", "s_t", "m_tp1", "p_t", "p_tp1"):
        assert np.array_equal(getattr(plain, f), getattr(shuffled, f)), f
    n = TOY["n_transitions"]
    a, b = np.asarray(plain.s_tp1), np.asarray(shuffled.s_tp1)
    for mode in range(a.shape[0]):
        for room in range(TOY["n_rooms"]):
            rows = slice(room * n, (room + 1) * n)
            before = sorted(map(bytes, a[mode, rows]))
            assert sorted(map(bytes, b[mode, rows])) == before  # the same targets, within the room
    moved = np.mean(np.any(a != b, axis=-1))
    assert moved > 0.9  # a permutation of 128 leaves about one row in place


def test_shuffle_targets_against_numpy():
    n_rooms, n = 3, 5
    s = jnp.arange(n_rooms * n)[:, None] * jnp.ones((1, 2), jnp.int32)
    one = synthetic(n_rooms * n).replace(s_tp1=s)
    out = np.asarray(shuffle_targets(jax.random.key(1), one, n_rooms).s_tp1[:, 0])
    for r in range(n_rooms):
        assert sorted(out[r * n : (r + 1) * n]) == list(range(r * n, (r + 1) * n))


@pytest.mark.slow
def test_motor_autoencoder_learns_to_give_m_back_and_starts_from_the_paired_weights():
    key = jax.random.key(7)
    t, p = toy("motor_autoencoder"), toy("predict")
    start = t.start(key)
    cfg = make_config(TOY | {"objective": "motor_autoencoder"})
    assert leaves_equal(network_params(cfg, start.params), p.start(key).params)
    data = t.data(key)
    state, losses = jax.vmap(t.chunk, in_axes=(0, 0, None))(start, data, 2)
    losses = np.asarray(losses)
    assert np.all(losses[:, -1] < losses[:, 0])
    # after more epochs, m comes back better than its mean does (the variance of uniform [-1, 1] motors is 1/3)
    state, losses = jax.vmap(t.chunk, in_axes=(0, 0, None))(state, data, 20)
    assert np.all(np.asarray(losses)[:, -1] < 0.5 / 3)


@pytest.mark.slow
def test_no_context_ignores_the_current_motor_state_and_sensation():
    t = toy("no_context")
    key = jax.random.key(9)
    params = jax.tree.map(lambda x: x[0], t.start(key).params)
    data = jax.tree.map(lambda x: x[0], t.data(key))
    m_t, s_t, m_tp1, s_tp1 = t.parts.batch(data, jnp.arange(64), None)
    a = t.parts.loss(params, m_t, s_t, m_tp1, s_tp1)
    b = t.parts.loss(params, -m_t, jnp.flip(s_t, 0), m_tp1, s_tp1)
    assert float(a) == float(b)
    predict = toy("predict").parts.loss(params, m_t, s_t, m_tp1, s_tp1)
    assert float(predict) != float(a)


def motor_grid_positions(cfg) -> np.ndarray:
    """The grid's sensor positions of the planar arm, base at the origin."""
    return np.asarray(sensor_position(motor_grid(cfg.grid_n), jnp.zeros(2), DEFAULT))


def numpy_d0(h: np.ndarray, p: np.ndarray) -> float:
    """The paper's D0 written out in numpy: p regressed onto h (with intercept), each set of pairwise distances over its
    maximum, the mean absolute difference over pairs i < j."""
    x = np.concatenate([p, np.ones((len(p), 1))], 1).astype(np.float64)
    q = x @ np.linalg.lstsq(x, h.astype(np.float64), rcond=None)[0]
    i, j = np.triu_indices(len(h), 1)
    d_h, d_q = np.linalg.norm(h[i] - h[j], axis=1), np.linalg.norm(q[i] - q[j], axis=1)
    return float(np.mean(np.abs(d_h / d_h.max() - d_q / d_q.max())))


@pytest.mark.slow
def test_sensory_views_are_the_pictures_a_static_run_at_the_origin_sees_in_its_own_rooms():
    cfg = make_config(TOY | {"objective": "sensory_autoencoder", "modes": ["static"]})
    t = make_train(cfg)
    key = jax.random.key(11)
    data = jax.tree.map(lambda x: x[0], t.data(key))
    rooms = rooms_of(jax.random.fold_in(key, 0), Exploration.of(cfg))[0]
    n = TOY["n_transitions"]
    seen = np.asarray(views(rooms, data.m_t, Exploration.of(cfg)))
    for r in range(TOY["n_rooms"]):
        rows = slice(r * n, (r + 1) * n)
        assert np.array_equal(seen[r, rows], np.asarray(data.s_t[rows])), r
    assert not np.array_equal(seen[0], seen[1])  # two rooms, two looks
    grid = np.asarray(t.views(key).grid)
    assert grid.shape == (TOY["n_rooms"], TOY["grid_n"] ** DEFAULT.n_motors, 3 * TOY["resolution"] ** 2)
    assert np.array_equal(grid, np.asarray(views(rooms, motor_grid(TOY["grid_n"]), Exploration.of(cfg))))


@pytest.mark.slow
def test_sensory_autoencoder_learns_to_give_s_back_and_leaves_the_predictor_untouched():
    key = jax.random.key(13)
    t = make_train(make_config(TOY | {"objective": "sensory_autoencoder", "n_epochs": 30}))
    start = t.start(key)
    data = t.data(key)
    state, losses = jax.vmap(t.chunk, in_axes=(0, 0, None))(start, data, 30)
    s = np.concatenate([data.s_t, data.s_tp1], 1).astype(np.float64) / 127.5 - 1.0
    constant = s.var(axis=1).mean(-1)  # the error of the best picture that ignores s: the data's mean picture
    # below 0.85 x that: 0.45 to 0.69 over seeds 0-4 and both modes (AMD EPYC); an encoder blind to s cannot go below 1
    assert np.all(np.asarray(losses)[:, -1] < 0.85 * constant)
    assert leaves_equal(state.params["net"], start.params["net"])  # no gradient reaches the motor network


@pytest.mark.slow
def test_sensory_evaluation_pools_the_rooms_into_one_d0_and_gives_each_rooms_median():
    cfg = make_config(TOY | {"objective": "sensory_autoencoder"})
    t = make_train(cfg)
    key = jax.random.key(17)
    state = jax.tree.map(lambda x: x[0], t.start(key))
    state, _ = t.chunk(state, jax.tree.map(lambda x: x[0], t.data(key)), 5)
    seen = t.views(key)
    out = t.evaluate(state.params, seen)
    head = SensoryAutoencoder(cfg.dim_h, seen.grid.shape[-1], tuple(cfg.predictor_hidden), param_init=cfg.init)
    h = np.asarray(
        head.apply(state.params["head"], np.asarray(seen.grid, np.float32) / 127.5 - 1.0, method="encode"), np.float64
    )
    p = np.asarray(motor_grid_positions(cfg))
    rooms = h.shape[0]
    assert np.asarray(out["h"]).shape == (rooms * len(p), cfg.dim_h)
    assert float(out["D0"]) == pytest.approx(numpy_d0(h.reshape(-1, cfg.dim_h), np.tile(p, (rooms, 1))), rel=2e-4)
    per_room = [numpy_d0(h[r], p) for r in range(rooms)]
    assert float(out["measures"]["D0_room_median"]) == pytest.approx(float(np.median(per_room)), rel=2e-4)
    assert float(out["D0"]) > max(per_room)  # pooled, h must also agree across the rooms
    with pytest.raises(ValueError, match="needs the run's views"):
        t.evaluate(state.params)


@pytest.mark.slow
def test_a_turning_camera_pools_its_pose_measures_over_the_rooms_as_it_pools_h():
    """With camera_yaw: motor, h read from the pictures of every room is measured against the configuration (x, y,
    r cos yaw, r sin yaw) and the yaws repeated once a room, as p is (they were one room's, and the pre-run check
    refused every such sweep on the shapes' mismatch). Traced only: the shapes are the claim."""
    cfg = make_config(TOY | {"objective": "sensory_autoencoder", "camera_yaw": "motor"})
    precheck.check(cfg)
    t = make_train(cfg)
    first = lambda k: jax.tree.map(lambda x: x[0], t.start(k).params)  # noqa: E731
    out = jax.eval_shape(lambda k: t.evaluate(first(k), t.views(k)), jax.random.key(0))
    grid = grid_poses(cfg.grid_n, Body.of(cfg))[0].shape[0]
    assert out["h"].shape[0] == TOY["n_rooms"] * grid
    assert out["grid_yaw"].shape == (TOY["n_rooms"] * grid,) and out["grid_p"].shape == (TOY["n_rooms"] * grid, 2)
    assert out["D0_pose"].shape == () and out["r2_pose"].shape == ()


@pytest.mark.slow
def test_the_sensory_autoencoders_chance_level_is_its_own_head_at_its_initial_weights():
    """emergence.chance_d0 for an objective that reads sensations: numpy's pooled D0 of the untrained head's h."""
    cfg = make_config(TOY | {"objective": "sensory_autoencoder", "modes": ["nominal"]})
    t = make_train(cfg)
    key = run_key(0, 0)
    seen = t.views(key)
    head = SensoryAutoencoder(cfg.dim_h, seen.grid.shape[-1], tuple(cfg.predictor_hidden), param_init=cfg.init)
    params = jax.tree.map(lambda x: x[0], t.start(key).params)["head"]
    h = np.asarray(head.apply(params, np.asarray(seen.grid, np.float32) / 127.5 - 1.0, method="encode"), np.float64)
    p = np.tile(motor_grid_positions(cfg), (h.shape[0], 1))
    assert chance_d0(cfg, 0, 1)[0] == pytest.approx(numpy_d0(h.reshape(-1, cfg.dim_h), p), rel=2e-4)


def test_an_objective_reading_sensations_is_refused_with_a_schedule_by_the_precheck():
    sched = {"schedule": [{"epochs": 1}, {"epochs": 1, "set": {"room_seed": 1}}]}
    cfg = make_config(TOY | {"objective": "sensory_autoencoder"} | sched)
    with pytest.raises(ConfigError, match="reads h from sensations, but a schedule"):
        precheck.check(cfg)


@pytest.mark.parametrize(
    "objective,spectra",
    [
        ("predict", {"sv_w_t", "sv_w_tp1"}),
        ("untrained", set()),
        ("motor_autoencoder", set()),
        ("no_context", {"sv_w_tp1"}),
    ],
)
def test_the_spectra_of_the_predictors_weights_on_h_are_recorded_only_where_the_objective_trains_them(
    objective, spectra
):
    """Untrained, the motor autoencoder (whose predictor is never used) and no_context's weights on its constant h_t
    keep their initial values: spectra of those would read as learned (traced only: which keys, not their values)."""
    t = toy(objective)
    first = lambda k: jax.tree.map(lambda x: x[0], t.start(k).params)  # noqa: E731
    out = jax.eval_shape(lambda k: t.evaluate(first(k)), jax.random.key(0))
    assert {k for k in out if k.startswith("sv_w")} == spectra
