"""A random walk of the base: a hop at t, then a step of 10 cm (Gaussian) before t+1, the arm moved at both."""

import jax
import jax.numpy as jnp

from mjx_space.plugins import register
from mjx_space.types import HOP, Moves


@register("exploration", "walk")
def walk(key, n, spec):
    k_m, k_hop, k_step = jax.random.split(key, 3)
    m = jax.random.uniform(k_m, (2, n, spec.body.n_motors), minval=-1.0, maxval=1.0)
    base_t = jax.random.uniform(k_hop, (n, 2), minval=-HOP, maxval=HOP)
    base_tp1 = jnp.clip(base_t + 0.1 * jax.random.normal(k_step, (n, 2)), -HOP, HOP)
    return Moves(m, jnp.stack([base_t, base_tp1]))
