"""Procrustes disparity between h and the positions: 0 when h is a rotated, scaled and shifted copy of p."""

import jax.numpy as jnp

from mjx_space.plugins import register


@register("measure", "procrustes")
def procrustes(h, p, grid_m):
    h = h - h.mean(0)
    q = jnp.zeros_like(h).at[:, : p.shape[1]].set(p - p.mean(0))
    h, q = h / jnp.linalg.norm(h), q / jnp.linalg.norm(q)
    return {"procrustes": 1.0 - jnp.sum(jnp.linalg.svd(q.T @ h, compute_uv=False)) ** 2}
