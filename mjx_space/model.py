"""The network: a motor encoder m -> h shared by m_t and m_t+1, and a predictor (h_t, h_t+1, s_t) -> s_t+1."""

from __future__ import annotations

from typing import Callable, Sequence

import flax.linen as nn
import jax
import jax.numpy as jnp

ACTIVATIONS: dict[str, Callable] = {"selu": nn.selu, "relu": nn.relu}
ENCODER_HIDDEN = (150, 100, 50)
PREDICTOR_HIDDEN = (200, 150, 100)
PRECISIONS = {"float32": jnp.float32, "bfloat16": jnp.bfloat16}


class MLP(nn.Module):
    """Dense layers with an activation between them and a linear output."""

    features: Sequence[int]
    activation: str = "selu"
    dtype: jnp.dtype = jnp.float32

    @nn.compact
    def __call__(self, x: jax.Array, data: jax.Array | None = None) -> jax.Array:
        """The MLP on x, or on x and data side by side (no gradient flows into data)."""
        for i, f in enumerate(self.features):
            if i == 0 and data is not None:
                x = InputDense(f, self.dtype, name="dense0")(x, data)
            else:
                x = nn.Dense(f, dtype=self.dtype, param_dtype=jnp.float32, name=f"dense{i}")(x)
            if i < len(self.features) - 1:
                x = ACTIVATIONS[self.activation](x)
        return x


class InputDense(nn.Module):
    """A dense layer on (x, data) laid side by side, as nn.Dense on their concatenation (same parameters).

    Written as x @ kernel[:n] + data @ kernel[n:] so that backpropagation skips the gradient
    with respect to the data (the 768 pixels of s_t), a third of the first layer's work.
    """

    features: int
    dtype: jnp.dtype = jnp.float32

    @nn.compact
    def __call__(self, x: jax.Array, data: jax.Array) -> jax.Array:
        n = x.shape[-1]
        kernel = self.param("kernel", nn.initializers.lecun_normal(), (n + data.shape[-1], self.features), jnp.float32)
        bias = self.param("bias", nn.initializers.zeros_init(), (self.features,), jnp.float32)
        kernel, x, data = kernel.astype(self.dtype), x.astype(self.dtype), jax.lax.stop_gradient(data).astype(self.dtype)
        return x @ kernel[:n] + data @ kernel[n:] + bias.astype(self.dtype)


class Predictor(nn.Module):
    """Encoder [4] -> 150 -> 100 -> 50 -> [dim_h]; predictor [2 dim_h + 768] -> 200 -> 150 -> 100 -> [768]."""

    dim_h: int = 3
    dim_s: int = 768
    activation: str = "selu"
    dtype: jnp.dtype = jnp.float32

    def setup(self):
        self.encoder = MLP((*ENCODER_HIDDEN, self.dim_h), self.activation, self.dtype)
        self.predictor = MLP((*PREDICTOR_HIDDEN, self.dim_s), self.activation, self.dtype)

    def encode(self, m: jax.Array) -> jax.Array:
        """The motor representation h of motor states m."""
        return self.encoder(m).astype(jnp.float32)

    def __call__(self, m_t: jax.Array, s_t: jax.Array, m_tp1: jax.Array) -> jax.Array:
        """The predicted s_t+1 (scaled to [-1, 1]) from m_t, s_t (scaled) and m_t+1."""
        h = self.encoder(jnp.concatenate([m_t, m_tp1], 0))
        h_t, h_tp1 = jnp.split(h, 2, axis=0)
        return self.predictor(jnp.concatenate([h_t, h_tp1], -1), s_t).astype(jnp.float32)


def scale_sensation(s: jax.Array) -> jax.Array:
    """uint8 pixels to [-1, 1], as in the paper's reference: s / 127.5 - 1."""
    return s.astype(jnp.float32) / 127.5 - 1.0


def first_layer_on_h(params, dim_h: int) -> tuple[jax.Array, jax.Array]:
    """The predictor's first-layer weights on h_t and on h_t+1, each (dim_h, 200)."""
    w = params["params"]["predictor"]["dense0"]["kernel"]
    return w[:dim_h], w[dim_h : 2 * dim_h]
