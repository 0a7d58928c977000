"""A wider network: 256-unit layers, the encoder reading m itself, the predictor (h_t, h_t+1, s_t)."""

import flax.linen as nn
import jax.numpy as jnp

from mjx_space.plugins import register
from mjx_space.types import Network


class Wide(nn.Module):
    dim_h: int
    dim_s: int

    def setup(self):
        self.encoder = nn.Sequential([nn.Dense(256), nn.selu, nn.Dense(256), nn.selu, nn.Dense(self.dim_h)])
        self.predictor = nn.Sequential([nn.Dense(256), nn.selu, nn.Dense(256), nn.selu, nn.Dense(self.dim_s)])

    def encode(self, m):
        return self.encoder(m)

    def __call__(self, m_t, s_t, m_tp1):
        return self.predictor(jnp.concatenate([self.encode(m_t), self.encode(m_tp1), s_t], -1))


register("network", "wide")(Network(lambda cfg, body, dim_s, precision: Wide(cfg.dim_h, dim_s)))
