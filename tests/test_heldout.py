"""The held-out loss: transitions in a run's own rooms that it never trains on, and the loss on them, computed apart."""

import jax
import numpy as np
import pytest

import mjx_space as ms
from mjx_space.config import ConfigError, make_config
from mjx_space.explore import explore_program
from mjx_space.loop import run_sweep
from mjx_space.model import scale_sensation
from mjx_space.train import HELDOUT_DRAW, make_train
from mjx_space.types import Exploration

TOY = dict(
    n_runs=2,
    n_rooms=2,
    n_transitions=64,
    n_heldout=32,
    n_epochs=2,
    batch_size=16,
    modes=["nominal", "static"],
    resolution=4,
    grid_n=3,
    n_alphas=3,
    chunk_epochs=1,
    precision="float32",
)


@pytest.fixture(scope="module")
def toy():
    """One training program for the module's tests: its data, start and held-out loss compile once."""
    return make_train(make_config(TOY))


def test_held_out_transitions_are_fewer_than_a_batch_or_negative_is_refused():
    with pytest.raises(ConfigError, match="n_heldout"):
        make_config(TOY | {"n_heldout": 4})  # 2 rooms x 4 < a batch of 16
    with pytest.raises(ConfigError, match="n_heldout"):
        make_config(TOY | {"n_heldout": -1})
    assert make_config({}).n_heldout == 0


@pytest.mark.slow
def test_held_out_transitions_are_the_runs_rooms_with_other_draws_and_their_loss_is_the_mse_by_hand(toy):
    t = toy
    key = jax.random.key(4)
    train, held = t.data(key), t.heldout(key)
    assert held.m_t.shape[:2] == (2, 2 * 32) and train.m_t.shape[:2] == (2, 2 * 64)
    assert not np.isin(np.asarray(held.m_t[0, :, 0]), np.asarray(train.m_t[0, :, 0])).any()  # other motor draws
    # The same rooms: the held-out draw's rooms are the training draw's, and its pictures are taken in them.
    spec = Exploration.of(make_config(TOY))
    rooms, _ = explore_program(jax.random.fold_in(key, 0), spec)
    held_rooms, _ = explore_program(jax.random.fold_in(key, 0), spec, draw=HELDOUT_DRAW)
    assert all(np.array_equal(a, b) for a, b in zip(jax.tree.leaves(rooms), jax.tree.leaves(held_rooms), strict=True))
    room = jax.tree.map(lambda x: x[1], rooms)
    rows = slice(32, 37)  # the second room's first held-out transitions, nominal
    tt, p, b, yaw = (
        np.asarray(x[0, rows], np.float64) for x in (held.turn_tp1, held.p_tp1, held.base_tp1, held.yaw_tp1)
    )
    eye = b + np.stack([np.cos(tt) * p[:, 0] - np.sin(tt) * p[:, 1], np.sin(tt) * p[:, 0] + np.cos(tt) * p[:, 1]], -1)
    img = ms.render(room, eye.astype(np.float32), yaw=(tt + yaw).astype(np.float32), resolution=4)
    assert np.mean(np.asarray(img).reshape(5, -1) == np.asarray(held.s_tp1[0, rows])) > 0.99
    # The loss: the mean squared error of the predicted s_t+1 over the held-out transitions (scaled as in training).
    params = jax.tree.map(lambda x: x[0], t.start(key).params)
    one = jax.tree.map(lambda x: x[1], held)
    pred = t.parts.model.apply(params, one.m_t, scale_sensation(one.s_t), one.m_tp1)
    want = np.mean((np.asarray(pred, np.float64) - np.asarray(scale_sensation(one.s_tp1), np.float64)) ** 2)
    assert float(t.heldout_loss(params, one)) == pytest.approx(want, rel=1e-5)


@pytest.mark.slow
def test_a_sweep_records_each_runs_held_out_loss_and_none_without(tmp_path, toy):
    res = run_sweep(make_config(TOY), tmp_path / "held", "held", progress=False, log=lambda *_: None)
    losses = [r["heldout_loss"] for r in res["runs"]]
    assert len(losses) == 4 and all(np.isfinite(losses)) and len(set(losses)) == 4
    # a trained predictor predicts new transitions of its rooms about as well as those it trained on, here better
    # than at its initial weights
    t = toy
    key = jax.random.fold_in(jax.random.PRNGKey(0), 0)
    untrained = float(
        t.heldout_loss(jax.tree.map(lambda x: x[0], t.start(key).params), jax.tree.map(lambda x: x[0], t.heldout(key)))
    )
    assert res["runs"][0]["heldout_loss"] < untrained
    plain = run_sweep(make_config(TOY | {"n_heldout": 0}), tmp_path / "plain", "p", progress=False, log=lambda *_: None)
    assert "heldout_loss" not in plain["runs"][0]
    assert [r["D0"] for r in plain["runs"]] == [r["D0"] for r in res["runs"]]  # holding out changes no trained number
