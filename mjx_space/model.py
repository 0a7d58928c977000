"""The network: a motor encoder m -> h shared by m_t and m_t+1, and a predictor (h_t, h_t+1, s_t) -> s_t+1."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import flax.linen as nn
import jax
import jax.numpy as jnp
import numpy as np

from mjx_space.choices import ENCODER_HIDDEN, INITS, PREDICTOR_HIDDEN
from mjx_space.motors import DEFAULT, Body, motor_features
from mjx_space.plugins import register
from mjx_space.types import Network, NetworkBase, NetworkModule  # noqa: F401  (NetworkBase: API)

ACTIVATIONS: dict[str, Callable] = {"selu": nn.selu, "relu": nn.relu}


@jax.custom_vjp
def bf16_matmul(x: jax.Array, w: jax.Array) -> jax.Array:
    """x @ w for float32 x (..., k) and w (k, n) with bfloat16 operands and float32 accumulation.

    The backward pass multiplies in bfloat16 too (AMX on this CPU; autodiff of a bfloat16 product
    would give bfloat16 gradients). Weights, activations and gradients stay float32 outside the
    products, and so does the optimiser.
    """
    return jnp.matmul(x.astype(jnp.bfloat16), w.astype(jnp.bfloat16), preferred_element_type=jnp.float32)


def _bf16_matmul_fwd(x, w):
    xb, wb = x.astype(jnp.bfloat16), w.astype(jnp.bfloat16)
    return jnp.matmul(xb, wb, preferred_element_type=jnp.float32), (xb, wb)


def _bf16_matmul_bwd(res, dy):
    xb, wb = res
    dyb = dy.astype(jnp.bfloat16)
    dx = jnp.matmul(dyb, transposed(wb), preferred_element_type=jnp.float32)
    dw = jnp.matmul(
        transposed(xb.reshape(-1, xb.shape[-1])), dyb.reshape(-1, dyb.shape[-1]), preferred_element_type=jnp.float32
    )
    return dx, dw


def transposed(a: jax.Array) -> jax.Array:
    """a with its last two axes swapped, as a row-major copy.

    XLA's CPU backend multiplies bfloat16 on AMX only when both operands are row-major; given a
    transpose (a layout change) it converts the operands to float32 instead, 4 to 5x slower here.
    The barrier on the flattened copy keeps XLA from folding the transpose back into the product.
    """
    t = jnp.swapaxes(a, -1, -2)
    return jax.lax.optimization_barrier(t.reshape(-1)).reshape(t.shape)


bf16_matmul.defvjp(_bf16_matmul_fwd, _bf16_matmul_bwd)


def matmul(precision: str) -> Callable[[jax.Array, jax.Array], jax.Array]:
    """The product of a dense layer at `precision` (one of config.PRECISIONS)."""
    return bf16_matmul if precision == "bfloat16" else jnp.matmul


def kernel_init(init: str, fan_in: int) -> Callable:
    """A dense kernel's initialiser for a layer of fan_in inputs.

    "torch": PyTorch's nn.Linear default, uniform in [-1/sqrt(fan_in), 1/sqrt(fan_in)] (the
    reference's); "lecun": Flax's default, lecun_normal (truncated normal, variance 1/fan_in).
    The fan-in is given, not read from the shape, so a kernel drawn in parts keeps the whole's.
    """
    if init == "torch":
        bound = 1.0 / np.sqrt(fan_in)
        return lambda key, shape, dtype=jnp.float32: jax.random.uniform(key, shape, dtype, -bound, bound)
    if init == "lecun":
        return lambda key, shape, dtype=jnp.float32: nn.initializers.lecun_normal()(key, (fan_in, shape[-1]), dtype)[
            : shape[0]
        ]
    raise ValueError(f"init: expected one of {INITS}, got {init!r}")


def bias_init(init: str, fan_in: int) -> Callable:
    """A dense bias's initialiser: uniform like the kernel for "torch", zeros for "lecun"."""
    if init == "torch":
        return kernel_init(init, fan_in)
    return nn.initializers.zeros_init()


class Dense(nn.Module):
    """x @ kernel + bias, the product at `precision` and the parameters drawn by `param_init` (see `kernel_init`)."""

    features: int
    precision: str = "float32"
    param_init: str = "lecun"

    @nn.compact
    def __call__(self, x: jax.Array) -> jax.Array:
        n = x.shape[-1]
        kernel = self.param("kernel", kernel_init(self.param_init, n), (n, self.features), jnp.float32)
        bias = self.param("bias", bias_init(self.param_init, n), (self.features,), jnp.float32)
        return matmul(self.precision)(x, kernel) + bias


class MLP(nn.Module):
    """Dense layers with an activation between them and a linear output."""

    features: Sequence[int]
    activation: str = "selu"
    precision: str = "float32"
    param_init: str = "lecun"

    @nn.compact
    def __call__(self, x: jax.Array, data: jax.Array | None = None) -> jax.Array:
        """The MLP on x, or on x and data side by side (no gradient flows into data)."""
        for i, f in enumerate(self.features):
            if i == 0 and data is not None:
                x = InputDense(f, self.precision, self.param_init, name="dense0")(x, data)
            else:
                x = Dense(f, self.precision, self.param_init, name=f"dense{i}")(x)
            if i < len(self.features) - 1:
                x = ACTIVATIONS[self.activation](x)
        return x


class InputDense(nn.Module):
    """A dense layer on (x, data) laid side by side: `Dense` on their concatenation, its kernel in two parts.

    x @ kernel_x + data @ kernel_data: backpropagation skips the gradient with respect to the data
    (the 768 pixels of s_t), a third of the first layer's work, and neither the forward pass
    (slice) nor the gradient (pad) copies the kernel. Both parts and the bias are drawn as for
    one layer on the concatenation (fan-in n_x + n_data).
    """

    features: int
    precision: str = "float32"
    param_init: str = "lecun"

    @nn.compact
    def __call__(self, x: jax.Array, data: jax.Array) -> jax.Array:
        n_x, n = x.shape[-1], x.shape[-1] + data.shape[-1]
        draw = kernel_init(self.param_init, n)
        if self.param_init == "lecun":
            full = lambda lo, hi: lambda key, shape, dtype: draw(key, (n, self.features), dtype)[lo:hi]
            kx, kd = full(0, n_x), full(n_x, n)
        else:
            kx = kd = draw
        kernel_x = self.param("kernel_x", kx, (n_x, self.features), jnp.float32)
        kernel_data = self.param("kernel_data", kd, (n - n_x, self.features), jnp.float32)
        bias = self.param("bias", bias_init(self.param_init, n), (self.features,), jnp.float32)
        dot = matmul(self.precision)
        return dot(x, kernel_x) + dot(jax.lax.stop_gradient(data), kernel_data) + bias


class Predictor(nn.Module):
    """Encoder [4 or 5] -> 150 -> 100 -> 50 -> [dim_h]; predictor [2 dim_h + 768] -> 200 -> 150 -> 100 -> [768] by
    default (the hidden widths are `encoder_hidden` and `predictor_hidden`).

    The encoder reads m through `motor_features(m, motor_input)` (5-D for "reference");
    `param_init` (the config's `init`) draws every layer (see `kernel_init`).

    precision "bfloat16" runs every product through `bf16_matmul`. The parameters are the same
    pytree at every precision, so a model trained at one can be evaluated at another.
    """

    dim_h: int = 3
    dim_s: int = 768
    activation: str = "selu"
    precision: str = "float32"
    param_init: str = "torch"
    motor_input: str = "reference"
    body: Body = DEFAULT
    encoder_hidden: tuple[int, ...] = ENCODER_HIDDEN
    predictor_hidden: tuple[int, ...] = PREDICTOR_HIDDEN

    def setup(self):
        self.encoder = MLP((*self.encoder_hidden, self.dim_h), self.activation, self.precision, self.param_init)
        self.predictor = MLP((*self.predictor_hidden, self.dim_s), self.activation, self.precision, self.param_init)

    def encode(self, m: jax.Array) -> jax.Array:
        """The motor representation h of motor states m (..., n_motors), read through `motor_features`."""
        return self.encoder(motor_features(m, self.motor_input, self.body))

    def __call__(self, m_t: jax.Array, s_t: jax.Array, m_tp1: jax.Array) -> jax.Array:
        """The predicted s_t+1 (scaled to [-1, 1]) from m_t, s_t (scaled) and m_t+1."""
        h = self.encode(jnp.concatenate([m_t, m_tp1], 0))
        h_t, h_tp1 = jnp.split(h, 2, axis=0)
        return self.predictor(jnp.concatenate([h_t, h_tp1], -1), s_t)


def scale_sensation(s: jax.Array) -> jax.Array:
    """uint8 pixels to [-1, 1], as in the paper's reference: s / 127.5 - 1."""
    return s.astype(jnp.float32) / 127.5 - 1.0


def first_layer_on_h(params, dim_h: int) -> tuple[jax.Array, jax.Array]:
    """The predictor's first-layer weights on h_t and on h_t+1, each (dim_h, 200)."""
    w = params["params"]["predictor"]["dense0"]["kernel_x"]
    return w[:dim_h], w[dim_h : 2 * dim_h]


def make_predictor(cfg, body: Body, dim_s: int, precision: str) -> Predictor:
    """The paper's network for a Config (its dim_h, hidden widths, activation, init and motor input)."""
    return Predictor(
        dim_h=cfg.dim_h,
        dim_s=dim_s,
        activation=cfg.activation,
        precision=precision,
        param_init=cfg.init,
        motor_input=cfg.motor_input,
        body=body,
        encoder_hidden=tuple(cfg.encoder_hidden),
        predictor_hidden=tuple(cfg.predictor_hidden),
    )


PREDICTOR = register("network", "predictor")(Network(make_predictor, weights_on_h=first_layer_on_h))
