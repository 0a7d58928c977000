"""The model's shape and sharing, the optimiser's schedule, and that training learns."""

import re

import flax.linen as nn
import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest

from mjx_space.body import motor_features, wrist_reading
from mjx_space.config import make_config
from mjx_space.explore import Transitions, grid_positions
from mjx_space.model import Dense, InputDense, Predictor, bf16_matmul, first_layer_on_h
from mjx_space.train import make_train

CFG = make_config(dict(n_runs=1, n_rooms=1, n_transitions=300, n_epochs=4, batch_size=64, grid_n=3, n_alphas=3))


def n_weights(**kw) -> int:
    params = Predictor(**kw).init(jax.random.PRNGKey(0), jnp.zeros((1, 4)), jnp.zeros((1, 768)), jnp.zeros((1, 4)))
    return sum(x.size for x in jax.tree.leaves(params))


def test_the_network_imports_no_simulator():
    """mjx_space.model needs the motor layout and features (mjx_space.motors), not MuJoCo or MJX."""
    import subprocess
    import sys

    code = "import sys, mjx_space.model; print(sorted(m for m in sys.modules if m.split('.')[0] == 'mujoco'))"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


@pytest.mark.slow
def test_model_shapes_and_shared_encoder():
    model = Predictor(dim_h=5)
    params = model.init(jax.random.PRNGKey(0), jnp.zeros((1, 4)), jnp.zeros((1, 768)), jnp.zeros((1, 4)))
    sizes = jax.tree.map(jnp.shape, params["params"])
    assert sizes["encoder"]["dense0"]["kernel"] == (5, 150)  # the reference's 5-D motor vector
    assert sizes["encoder"]["dense3"]["kernel"] == (50, 5)
    assert sizes["predictor"]["dense0"]["kernel_x"] == (2 * 5, 200)
    assert sizes["predictor"]["dense0"]["kernel_data"] == (768, 200)
    assert sizes["predictor"]["dense3"]["kernel"] == (100, 768)
    assert set(params["params"]) == {"encoder", "predictor"}  # one encoder for m_t and m_t+1
    w_t, w_tp1 = first_layer_on_h(params, 5)
    assert w_t.shape == w_tp1.shape == (5, 200)
    assert n_weights(motor_input="paper") == 298_871  # the paper's network, counted by hand in docs/reference.md
    assert n_weights() == 298_871 + 150  # one more input to the encoder's first layer


def test_torch_init_is_uniform_within_one_over_sqrt_fan_in_biases_included():
    """PyTorch's nn.Linear default: weights and biases U(-1/sqrt(fan_in), 1/sqrt(fan_in)), variance 1/(3 fan_in)."""
    p = Dense(400, param_init="torch").init(jax.random.PRNGKey(2), jnp.zeros((1, 300)))["params"]
    bound = 1 / np.sqrt(300)
    for name, rtol in (("kernel", 0.02), ("bias", 0.2)):
        a = np.asarray(p[name])
        assert np.abs(a).max() <= bound and np.abs(a).max() > 0.95 * bound
        np.testing.assert_allclose(a.var(), bound**2 / 3, rtol=rtol)
        assert abs(a.mean()) < 4 * a.std() / np.sqrt(a.size)


def test_torch_init_of_the_split_input_layer_uses_the_whole_fan_in():
    p = InputDense(200, param_init="torch").init(jax.random.PRNGKey(5), jnp.zeros((1, 6)), jnp.zeros((1, 768)))[
        "params"
    ]
    bound = 1 / np.sqrt(774)
    for name in ("kernel_x", "kernel_data", "bias"):
        a = np.asarray(p[name])
        assert np.abs(a).max() <= bound and np.abs(a).max() > 0.9 * bound
        np.testing.assert_allclose(a.var(), bound**2 / 3, rtol=0.02 if a.size > 10_000 else 0.25)


def test_lecun_init_has_zero_biases_and_variance_one_over_fan_in():
    p = Dense(400, param_init="lecun").init(jax.random.PRNGKey(2), jnp.zeros((1, 300)))["params"]
    assert not np.any(np.asarray(p["bias"]))
    np.testing.assert_allclose(np.asarray(p["kernel"]).std(), 1 / np.sqrt(300), rtol=0.02)


@pytest.mark.slow
def test_predictor_init_reaches_every_layer():
    """The model's `param_init` is used by all seven layers: every bias is non-zero under torch, zero under lecun."""
    for init, nonzero in (("torch", True), ("lecun", False)):
        params = Predictor(param_init=init).init(
            jax.random.PRNGKey(0), jnp.zeros((1, 4)), jnp.zeros((1, 768)), jnp.zeros((1, 4))
        )
        biases = [v["bias"] for part in params["params"].values() for v in part.values()]
        assert len(biases) == 8 and all(bool(np.any(np.asarray(b))) == nonzero for b in biases)


def test_wrist_reading_is_the_wrapped_compensating_angle():
    """wrap(-(theta_1 + theta_2 + theta_3)) / pi in [-1, 1), theta_i = pi m_i, against numpy's complex angle."""
    m = np.random.default_rng(0).uniform(-1, 1, (1000, 4))
    expected = np.angle(np.exp(-1j * np.pi * m[:, :3].sum(1))) / np.pi
    w = np.asarray(wrist_reading(jnp.asarray(m, jnp.float32)))[:, 0]
    np.testing.assert_allclose(w, expected, atol=1e-5)
    assert w.min() >= -1 and w.max() < 1
    np.testing.assert_allclose(np.asarray(wrist_reading(jnp.array([[1.0, 0.0, 0.0, 0.0]]))), [[-1.0]])


@pytest.mark.slow
def test_encoder_reads_the_reference_5d_vector_and_the_paper_4d_state():
    """encode(m) is the encoder MLP on (m_1, m_2, m_3, w, m_4) for "reference" and on m for "paper"."""
    m = np.random.default_rng(1).uniform(-1, 1, (16, 4)).astype(np.float32)
    w = np.angle(np.exp(-1j * np.pi * m[:, :3].sum(1)))[:, None] / np.pi
    for motor_input, x in (("reference", np.concatenate([m[:, :3], w, m[:, 3:]], 1)), ("paper", m)):
        model = Predictor(motor_input=motor_input)
        params = model.init(jax.random.PRNGKey(0), m, jnp.zeros((16, 768)), m)
        direct = nn.apply(lambda mdl, x: mdl.encoder(x), model)(params, jnp.asarray(x, jnp.float32))
        np.testing.assert_allclose(model.apply(params, m, method=Predictor.encode), direct, rtol=1e-5, atol=1e-5)
    assert motor_features(jnp.asarray(m), "paper").shape == (16, 4)


def test_variants_of_the_wrist_reading():
    """unwrapped: -(m_1 + m_2 + m_3); cos_sin: cos and sin of -pi (m_1 + m_2 + m_3); m passes through."""
    m = np.random.default_rng(2).uniform(-1, 1, (64, 4)).astype(np.float32)
    a = -np.pi * m[:, :3].sum(1)
    for kind, extra in (("unwrapped", a[:, None] / np.pi), ("cos_sin", np.c_[np.cos(a), np.sin(a)])):
        f = np.asarray(motor_features(jnp.asarray(m), kind))
        np.testing.assert_allclose(f, np.concatenate([m[:, :3], extra, m[:, 3:]], 1), atol=2e-6)
    # the reference's reading is cos_sin's angle, wrapped
    cs = np.asarray(motor_features(jnp.asarray(m), "cos_sin"))[:, 3:5]
    np.testing.assert_allclose(
        np.arctan2(cs[:, 1], cs[:, 0]) / np.pi, np.asarray(wrist_reading(jnp.asarray(m)))[:, 0], atol=1e-5
    )
    with pytest.raises(ValueError, match="motor_input"):
        motor_features(jnp.asarray(m), "polar")


@pytest.mark.slow
def test_swapping_motor_states_swaps_h_inputs():
    """The same encoder serves m_t and m_t+1: swapping them equals swapping the weight rows."""
    model = Predictor()
    params = model.init(jax.random.PRNGKey(1), jnp.zeros((1, 4)), jnp.zeros((1, 768)), jnp.zeros((1, 4)))
    rng = np.random.default_rng(0)
    m1, m2, s = rng.uniform(-1, 1, (8, 4)), rng.uniform(-1, 1, (8, 4)), rng.uniform(-1, 1, (8, 768))
    w = params["params"]["predictor"]["dense0"]["kernel_x"]
    swapped = jax.tree.map(lambda x: x, params)
    swapped["params"]["predictor"]["dense0"]["kernel_x"] = jnp.concatenate([w[3:6], w[0:3]])
    np.testing.assert_allclose(model.apply(params, m1, s, m2), model.apply(swapped, m2, s, m1), atol=1e-5)


def test_input_dense_is_a_dense_layer_on_the_concatenation():
    """Output and kernel gradient match numpy's dense layer on [x, data]; no gradient reaches data."""
    rng = np.random.default_rng(2)
    x, data = rng.normal(size=(16, 6)).astype(np.float32), rng.normal(size=(16, 768)).astype(np.float32)
    layer = InputDense(200)
    params = layer.init(jax.random.PRNGKey(0), x, data)
    p = params["params"]
    kernel = np.concatenate([p["kernel_x"], p["kernel_data"]])
    xd = np.concatenate([x, data], 1)
    np.testing.assert_allclose(layer.apply(params, x, data), xd @ kernel, rtol=1e-4, atol=1e-4)
    dy = rng.normal(size=(16, 200)).astype(np.float32)
    g_params, g_data = jax.grad(lambda p, d: jnp.sum(layer.apply(p, x, d) * dy), argnums=(0, 1))(params, data)
    g = g_params["params"]
    np.testing.assert_allclose(np.concatenate([g["kernel_x"], g["kernel_data"]]), xd.T @ dy, rtol=1e-4, atol=1e-3)
    np.testing.assert_allclose(g["bias"], dy.sum(0), rtol=1e-4, atol=1e-4)
    assert not np.any(np.asarray(g_data))


def test_input_dense_draws_both_parts_as_lecun_normal_on_the_whole_fan_in():
    """Each part has nn.Dense's initial spread for fan-in 6 + 768 (variance 1/774), mean 0."""
    layer = InputDense(200, param_init="lecun")
    p = layer.init(jax.random.PRNGKey(5), jnp.zeros((1, 6)), jnp.zeros((1, 768)))["params"]
    for part in (p["kernel_x"], p["kernel_data"]):
        a = np.asarray(part)
        assert abs(a.mean()) < 4 * a.std() / np.sqrt(a.size)
        np.testing.assert_allclose(a.std(), 1 / np.sqrt(774), rtol=0.1 if a.size < 2000 else 0.01)
    assert not np.allclose(p["kernel_x"], p["kernel_data"][:6])  # independent draws


def test_bf16_matmul_is_the_product_of_rounded_operands_forward_and_backward():
    """Forward, dx and dw equal float64 numpy products of the bfloat16-rounded operands, returned as float32.

    Checked as one pair and vmapped over 3 (as the sweep vmaps modes), under jit.
    """
    rng = np.random.default_rng(3)
    x, w, dy = (rng.normal(size=s).astype(np.float32) for s in ((3, 64, 200), (3, 200, 150), (3, 64, 150)))
    r = lambda a: np.asarray(jnp.asarray(a).astype(jnp.bfloat16).astype(jnp.float32), np.float64)

    def forward_backward(x, w, dy):
        y, vjp = jax.vjp(bf16_matmul, x, w)
        return (y, *vjp(dy))

    for y, dx, dw in (forward_backward(x[0], w[0], dy[0]), jax.jit(jax.vmap(forward_backward))(x, w, dy)):
        assert y.dtype == dx.dtype == dw.dtype == jnp.float32
        i = slice(None) if y.ndim == 3 else 0
        np.testing.assert_allclose(y, r(x[i]) @ r(w[i]), rtol=1e-5, atol=1e-4)
        np.testing.assert_allclose(dx, r(dy[i]) @ np.swapaxes(r(w[i]), -1, -2), rtol=1e-5, atol=1e-4)
        np.testing.assert_allclose(dw, np.swapaxes(r(x[i]), -1, -2) @ r(dy[i]), rtol=1e-5, atol=1e-3)


def _dot_operand_types(hlo: str) -> list[set[str]]:
    """Element types of the operands of each product in compiled HLO text, but those on h (dim_h = 3 wide)."""
    out = []
    for comp in hlo.split("\n\n"):
        params = re.findall(r"= (\w+)\[([\d,]*)\]\{[^}]*\} parameter\(", comp)
        if " dot(" in comp and not any(3 in map(int, shape.split(",")) for _, shape in params):
            out.append({dtype for dtype, _ in params})
    return out


@pytest.mark.slow
@pytest.mark.skipif(jax.default_backend() != "cpu", reason="XLA's CPU backend")
def test_bf16_step_multiplies_in_bfloat16_forward_and_backward():
    """No product of a bfloat16 training step falls back to float32 (XLA does that for transposed operands)."""
    model = Predictor(precision="bfloat16")
    m, s = jnp.zeros((2, 128, 4)), jnp.zeros((2, 128, 768))  # vmapped over 2, as over modes
    params = jax.vmap(lambda k: model.init(k, m[0], s[0], m[0]))(jax.random.split(jax.random.PRNGKey(0), 2))
    grad = jax.jit(jax.vmap(jax.grad(lambda p, m, s: jnp.mean(model.apply(p, m, s, m) ** 2))))
    types = _dot_operand_types(grad.lower(params, m, s).compile().as_text())
    assert len(types) >= 16  # 7 layers x (forward, dx, dw), less the dx of m and s and the 3 products on h
    assert all(t == {"bf16"} for t in types), types


@pytest.mark.slow
def test_bfloat16_model_is_close_to_float32_with_the_same_parameters():
    rng = np.random.default_rng(4)
    m1, m2, s = rng.uniform(-1, 1, (32, 4)), rng.uniform(-1, 1, (32, 4)), rng.uniform(-1, 1, (32, 768))
    f32, bf16 = Predictor(), Predictor(precision="bfloat16")
    params = f32.init(jax.random.PRNGKey(0), m1, s, m2)
    assert jax.tree.structure(params) == jax.tree.structure(bf16.init(jax.random.PRNGKey(0), m1, s, m2))
    for method in (None, Predictor.encode):
        args = (m1, s, m2) if method is None else (m1,)
        a, b = (np.asarray(model.apply(params, *args, method=method)) for model in (f32, bf16))
        assert b.dtype == np.float32
        assert 0 < np.linalg.norm(a - b) / np.linalg.norm(a) < 2e-2


def test_the_metric_sees_h_from_float32_products_at_any_training_precision():
    cfg = make_config({**CFG.to_dict(), "precision": "bfloat16"})
    params = Predictor().init(jax.random.PRNGKey(0), jnp.zeros((1, 4)), jnp.zeros((1, 768)), jnp.zeros((1, 4)))
    grid_m, _ = grid_positions(cfg.grid_n)
    np.testing.assert_array_equal(
        make_train(cfg).evaluate(params)["h"], Predictor().apply(params, grid_m, method=Predictor.encode)
    )


def test_schedule_falls_to_ratio_after_n_epochs():
    t = make_train(CFG)
    n = t.steps_per_epoch
    assert n == 300 // 64  # the last partial batch is dropped
    np.testing.assert_allclose(t.parts.schedule(n * CFG.n_epochs), CFG.lr * CFG.lr_final_ratio, rtol=1e-5)
    np.testing.assert_allclose(
        [t.parts.schedule(0), t.parts.schedule(n - 1)], [CFG.lr, CFG.lr], rtol=1e-6
    )  # constant within an epoch
    ratio = CFG.lr_final_ratio ** (1 / CFG.n_epochs)
    np.testing.assert_allclose(
        [t.parts.schedule(e * n) for e in range(CFG.n_epochs)], CFG.lr * ratio ** np.arange(CFG.n_epochs), rtol=1e-5
    )


@pytest.mark.slow
def test_adam_steps_follow_the_schedule():
    """Adam's first update moves each weight by the learning rate (m / sqrt(v) = sign(g)); after one epoch by less."""
    t = make_train(CFG)
    state = t.parts.init(jax.random.PRNGKey(0))
    one = make_config({**CFG.to_dict(), "n_transitions": 64, "batch_size": 64})  # one step per epoch
    t1 = make_train(one)
    data = synthetic(64)
    s1, _ = t1.chunk(state, data, 1)
    step = np.abs(
        np.asarray(
            s1.params["params"]["predictor"]["dense1"]["kernel"]
            - state.params["params"]["predictor"]["dense1"]["kernel"]
        )
    )
    moved = step[step > 0]
    np.testing.assert_allclose(np.median(moved), one.lr, rtol=1e-2)
    assert int(jax.tree.leaves(s1.opt_state)[0]) == 1


@pytest.mark.slow
def test_the_schedule_reaches_the_optimiser():
    """Two configs differing only in lr_final_ratio: the same first step, second steps in the ratio of their rates.

    With one step per epoch the first update uses lr in both, so the second step's gradients and
    Adam moments are the same too, and its update scales with the schedule's rate alone.
    """
    state = make_train(CFG).parts.init(jax.random.PRNGKey(0))
    data = synthetic(64)
    kernel = lambda s: np.asarray(s.params["params"]["predictor"]["dense1"]["kernel"], np.float64)
    steps = {}
    for ratio in (1.0, 1e-2):
        t = make_train(make_config({**CFG.to_dict(), "n_transitions": 64, "batch_size": 64, "lr_final_ratio": ratio}))
        s1, _ = t.chunk(state, data, 1)
        s2, _ = t.chunk(s1, data, 1)
        steps[ratio] = (kernel(s1), kernel(s2) - kernel(s1))
    np.testing.assert_array_equal(steps[1.0][0], steps[1e-2][0])
    big = np.abs(steps[1.0][1]) > 1e-4
    np.testing.assert_allclose(
        np.median(steps[1e-2][1][big] / steps[1.0][1][big]), 1e-2 ** (1 / CFG.n_epochs), rtol=1e-3
    )


def synthetic(n=300, seed=0):
    """s_t+1 is a function of m_t+1 alone: a learnable toy problem."""
    rng = np.random.default_rng(seed)
    m_t, m_tp1 = rng.uniform(-1, 1, (n, 4)), rng.uniform(-1, 1, (n, 4))
    proj = rng.normal(size=(4, 768))
    img = lambda m: np.clip(127.5 + 60 * np.tanh(m @ proj), 0, 255).astype(np.uint8)
    z, a = np.zeros((n, 2)), np.zeros(n)
    return Transitions(
        jnp.asarray(m_t), jnp.asarray(img(m_t)), jnp.asarray(m_tp1), jnp.asarray(img(m_tp1)), z, z, z, z, a, a, a, a
    )


@pytest.mark.slow
def test_training_lowers_the_loss_and_is_pure():
    t = make_train(CFG)
    data = synthetic()
    state = t.parts.init(jax.random.PRNGKey(0))
    chunk = jax.jit(t.chunk, static_argnums=2)
    s1, losses = chunk(state, data, 4)
    assert int(s1.epoch) == 4
    assert np.all(np.diff(np.asarray(losses)) < 0) and losses[-1] < 0.85 * losses[0]
    s2, losses2 = chunk(state, data, 4)
    np.testing.assert_array_equal(losses, losses2)
    # two chunks of two epochs are the same as one of four (the host loop's chunking changes nothing)
    a, la = chunk(state, data, 2)
    b, lb = chunk(a, data, 2)
    np.testing.assert_allclose(np.r_[la, lb], losses, rtol=1e-6)
    for x, y in zip(jax.tree.leaves(b.params), jax.tree.leaves(s1.params)):
        np.testing.assert_allclose(x, y, rtol=1e-5, atol=1e-6)


@pytest.mark.slow
def test_each_epoch_reshuffles():
    """The batches the epoch code draws: distinct samples, a new order after each epoch, the same for the same state."""
    t = make_train(CFG)
    state = t.parts.init(jax.random.PRNGKey(0))
    after, _ = t.chunk(state, synthetic(), 1)
    first, second = np.asarray(t.parts.batches(state)), np.asarray(t.parts.batches(after))
    assert first.shape == (t.steps_per_epoch, CFG.batch_size)
    for b in (first, second):
        assert len(set(b.ravel())) == b.size and b.min() >= 0 and b.max() < 300
    assert not np.array_equal(first, second)
    np.testing.assert_array_equal(t.parts.batches(state), first)


def test_evaluate_gives_metrics_of_the_grid():
    """D0 and D10 of the evaluation are the paper's formula (numpy) on its h and the grid's MuJoCo positions.

    On a grid of 4 values per motor: with 3 the positions lie on a line, and the regression of h on
    them is rank-deficient (its solution then turns on float rounding).
    """
    from test_metric import paper_D

    from mjx_space.body import Body, body_model

    cfg = CFG.replace(grid_n=4)
    t = make_train(cfg)
    out = t.evaluate(t.parts.init(jax.random.PRNGKey(0)).params)
    assert out["h"].shape == (256, 3) and out["profile"].shape == (3,)
    model = body_model(Body.of(cfg))
    data = mujoco.MjData(model)
    p = []
    for m in np.asarray(out["grid_m"], np.float64):
        theta = np.pi * m[: cfg.n_joints]
        data.qpos[:] = [0.0, 0.0, *theta, -theta.sum()]
        mujoco.mj_kinematics(model, data)
        p.append(data.site_xpos[0, :2].copy())
    p = np.array(p)
    np.testing.assert_allclose(out["grid_p"], p, atol=1e-5)
    assert np.linalg.matrix_rank(np.c_[p, np.ones(len(p))]) == 3
    h = np.asarray(out["h"], np.float64)
    np.testing.assert_allclose(out["D0"], paper_D(h, p, 0.0), rtol=2e-4)
    np.testing.assert_allclose(out["D10"], paper_D(h, p, 10.0), rtol=2e-4)


@pytest.mark.slow
def test_experiment_is_one_pure_program():
    cfg = make_config(dict(n_rooms=1, n_transitions=64, n_epochs=1, batch_size=32, grid_n=3, n_alphas=2))
    run = jax.jit(make_train(cfg).experiment)
    losses, metrics = run(jax.random.PRNGKey(0))
    assert losses.shape == (3, 1) and metrics["D0"].shape == (3,)
    losses2, _ = run(jax.random.PRNGKey(0))
    np.testing.assert_array_equal(losses, losses2)


def test_batch_larger_than_data_is_refused():
    with pytest.raises(ValueError, match="batch_size"):
        make_train(CFG.__class__(n_rooms=1, n_transitions=10, batch_size=64))


@pytest.mark.slow
def test_noise_has_the_requested_std_and_leaves_the_world_clean():
    cfg = make_config({**CFG.to_dict(), "noise_motor": 0.2, "noise_sensor": 0.5})
    t, clean_t = make_train(cfg), make_train(CFG)
    data = synthetic(300)
    before = jax.tree.map(np.array, data)
    idx = jnp.arange(256)
    clean = [np.asarray(x) for x in clean_t.parts.batch(data, idx, None)]
    np.testing.assert_allclose(clean[1], np.asarray(data.s_t[:256], np.float32) / 127.5 - 1.0, atol=1e-6)
    noisy = [np.asarray(x) for x in t.parts.batch(data, idx, jax.random.PRNGKey(1))]
    for x, y, std in zip(noisy, clean, (0.2, 0.5, 0.2, 0.5)):
        d = (x - y).ravel()
        assert abs(d.std() / std - 1) < 0.1 and abs(d.mean()) < 0.1 * std
    assert not np.allclose(noisy[0] - clean[0], noisy[2] - clean[2])  # m_t and m_t+1 draw their own noise
    again = np.asarray(t.parts.batch(data, idx, jax.random.PRNGKey(2))[0])
    assert not np.allclose(again, noisy[0])
    for a, b in zip(jax.tree.leaves(before), jax.tree.leaves(data)):
        np.testing.assert_array_equal(a, b)
    state, losses = t.chunk(t.parts.init(jax.random.PRNGKey(0)), data, 2)
    assert np.all(np.isfinite(losses)) and int(state.epoch) == 2


@pytest.mark.slow
def test_the_hidden_widths_are_keys_that_change_the_layers_and_nothing_else():
    """encoder_hidden and predictor_hidden give the predictor's layers their widths (the defaults: the reference's);
    other layer, the input and the output, stays as the config says."""
    from mjx_space.experiments import load_config
    from mjx_space.model import make_predictor
    from mjx_space.motors import DEFAULT

    def shapes(**keys):
        cfg = load_config("smoke", overrides=keys)
        net = make_predictor(cfg, DEFAULT, 768, "float32")
        params = net.init(jax.random.key(0), jnp.zeros((2, 4)), jnp.zeros((2, 768)), jnp.zeros((2, 4)))["params"]
        enc = [params["encoder"][f"dense{i}"]["kernel"].shape for i in range(len(params["encoder"]))]
        pred = [params["predictor"]["dense0"]["kernel_x"].shape[1]]
        pred += [params["predictor"][f"dense{i}"]["kernel"].shape[1] for i in range(1, len(params["predictor"]))]
        return enc, pred

    assert shapes() == ([(5, 150), (150, 100), (100, 50), (50, 3)], [200, 150, 100, 768])
    assert shapes(encoder_hidden=[300, 200, 100], predictor_hidden=[400]) == (
        [(5, 300), (300, 200), (200, 100), (100, 3)],
        [400, 768],
    )
