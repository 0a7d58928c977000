"""The network: a motor encoder m -> h shared by m_t and m_t+1, and a predictor (h_t, h_t+1, s_t) -> s_t+1."""

from __future__ import annotations

from typing import Callable, Sequence

import flax.linen as nn
import jax
import jax.numpy as jnp

ACTIVATIONS: dict[str, Callable] = {"selu": nn.selu, "relu": nn.relu}
ENCODER_HIDDEN = (150, 100, 50)
PREDICTOR_HIDDEN = (200, 150, 100)
PRECISIONS = ("float32", "bfloat16")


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
    dw = jnp.matmul(transposed(xb.reshape(-1, xb.shape[-1])), dyb.reshape(-1, dyb.shape[-1]),
                    preferred_element_type=jnp.float32)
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
    """The product of a dense layer at `precision` (one of PRECISIONS)."""
    return bf16_matmul if precision == "bfloat16" else jnp.matmul


def _dense_dot_general(mode: str):
    """nn.Dense's dot_general (always x @ kernel there) through `matmul(mode)`."""
    def dot_general(lhs, rhs, dimension_numbers, precision=None, preferred_element_type=None):
        return matmul(mode)(lhs, rhs)
    return dot_general


class MLP(nn.Module):
    """Dense layers with an activation between them and a linear output."""

    features: Sequence[int]
    activation: str = "selu"
    precision: str = "float32"

    @nn.compact
    def __call__(self, x: jax.Array, data: jax.Array | None = None) -> jax.Array:
        """The MLP on x, or on x and data side by side (no gradient flows into data)."""
        for i, f in enumerate(self.features):
            if i == 0 and data is not None:
                x = InputDense(f, self.precision, name="dense0")(x, data)
            elif self.precision == "float32":
                x = nn.Dense(f, name=f"dense{i}")(x)
            else:
                x = nn.Dense(f, dot_general=_dense_dot_general(self.precision), name=f"dense{i}")(x)
            if i < len(self.features) - 1:
                x = ACTIVATIONS[self.activation](x)
        return x


class InputDense(nn.Module):
    """A dense layer on (x, data) laid side by side: nn.Dense on their concatenation, its kernel in two parts.

    x @ kernel_x + data @ kernel_data: backpropagation skips the gradient with respect to the data
    (the 768 pixels of s_t), a third of the first layer's work, and neither the forward pass
    (slice) nor the gradient (pad) copies the kernel. Both parts are drawn as nn.Dense's
    lecun_normal kernel on the concatenation (fan-in n_x + n_data).
    """

    features: int
    precision: str = "float32"

    @nn.compact
    def __call__(self, x: jax.Array, data: jax.Array) -> jax.Array:
        n_x, n = x.shape[-1], x.shape[-1] + data.shape[-1]

        def part(lo: int, hi: int) -> Callable:
            return lambda key, shape, dtype: nn.initializers.lecun_normal()(key, (n, self.features), dtype)[lo:hi]

        kernel_x = self.param("kernel_x", part(0, n_x), (n_x, self.features), jnp.float32)
        kernel_data = self.param("kernel_data", part(n_x, n), (n - n_x, self.features), jnp.float32)
        bias = self.param("bias", nn.initializers.zeros_init(), (self.features,), jnp.float32)
        dot = matmul(self.precision)
        return dot(x, kernel_x) + dot(jax.lax.stop_gradient(data), kernel_data) + bias


class Predictor(nn.Module):
    """Encoder [4] -> 150 -> 100 -> 50 -> [dim_h]; predictor [2 dim_h + 768] -> 200 -> 150 -> 100 -> [768].

    precision "bfloat16" runs every product through `bf16_matmul`. The parameters are the same
    pytree at every precision, so a model trained at one can be evaluated at another.
    """

    dim_h: int = 3
    dim_s: int = 768
    activation: str = "selu"
    precision: str = "float32"

    def setup(self):
        self.encoder = MLP((*ENCODER_HIDDEN, self.dim_h), self.activation, self.precision)
        self.predictor = MLP((*PREDICTOR_HIDDEN, self.dim_s), self.activation, self.precision)

    def encode(self, m: jax.Array) -> jax.Array:
        """The motor representation h of motor states m."""
        return self.encoder(m)

    def __call__(self, m_t: jax.Array, s_t: jax.Array, m_tp1: jax.Array) -> jax.Array:
        """The predicted s_t+1 (scaled to [-1, 1]) from m_t, s_t (scaled) and m_t+1."""
        h = self.encoder(jnp.concatenate([m_t, m_tp1], 0))
        h_t, h_tp1 = jnp.split(h, 2, axis=0)
        return self.predictor(jnp.concatenate([h_t, h_tp1], -1), s_t)


def scale_sensation(s: jax.Array) -> jax.Array:
    """uint8 pixels to [-1, 1], as in the paper's reference: s / 127.5 - 1."""
    return s.astype(jnp.float32) / 127.5 - 1.0


def first_layer_on_h(params, dim_h: int) -> tuple[jax.Array, jax.Array]:
    """The predictor's first-layer weights on h_t and on h_t+1, each (dim_h, 200)."""
    w = params["params"]["predictor"]["dense0"]["kernel_x"]
    return w[:dim_h], w[dim_h : 2 * dim_h]
