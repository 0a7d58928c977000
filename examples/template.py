"""A template to copy: a network, an exploration, a world, a measure and an objective, each under a name of yours.

Copy this file and template.yaml, rename the components and change their bodies. Then
`python -m mjx_space.sweep --config template.yaml --experiment template --check` tries them at the run's sizes, and
`mypy --follow-imports=silent template.py` checks them against their types (`mjx_space.types`), the only module
of the package a plugin needs beside the registry (`mjx_space.plugins`).
docs/extending.md says what each one receives and gives.
"""

from __future__ import annotations

from typing import Any

import flax.linen as nn
import jax
import jax.numpy as jnp

from mjx_space.plugins import get, register
from mjx_space.types import HOP, Apply, Batch, Exploration, Moves, Network, NetworkBase, Objective, SensorPose, World

ROOM: World = get("world", "room")  # the built-in world, reused: its rooms and our camera


class Small(NetworkBase):
    """An encoder m -> h (two 128-unit layers) shared by m_t and m_t+1, and a predictor (h_t, h_t+1, s_t) -> s_t+1."""

    dim_h: int
    dim_s: int

    def setup(self) -> None:
        self.encoder = nn.Sequential([nn.Dense(128), nn.selu, nn.Dense(128), nn.selu, nn.Dense(self.dim_h)])
        self.predictor = nn.Sequential([nn.Dense(128), nn.selu, nn.Dense(self.dim_s)])

    def encode(self, m: jax.Array) -> jax.Array:
        return self.encoder(m)

    def __call__(self, m_t: jax.Array, s_t: jax.Array, m_tp1: jax.Array) -> jax.Array:
        return self.predictor(jnp.concatenate([self.encode(m_t), self.encode(m_tp1), s_t], -1))


register("network", "my_network")(Network(lambda cfg, body, dim_s, precision: Small(cfg.dim_h, dim_s)))


@register("exploration", "my_exploration")
def my_exploration(key: jax.Array, n: int, spec: Exploration) -> Moves:
    """Motor states uniform in [-1, 1] at t and t+1; the base hops to a uniform place at t and stays there for t+1."""
    k_m, k_base = jax.random.split(key)
    m = jax.random.uniform(k_m, (2, n, spec.body.n_motors), minval=-1.0, maxval=1.0)
    base = jnp.stack([jax.random.uniform(k_base, (n, 2), minval=-HOP, maxval=HOP)] * 2)
    if spec.hop_z > 0:  # a flying base: its height, here the floor's
        base = jnp.concatenate([base, jnp.zeros((2, n, 1))], -1)
    turn = jnp.zeros((2, n)) if spec.body.turns else None  # a turning camera: the base's yaw, here none
    return Moves(m, base, turn)


def grey(room: Any, pose: SensorPose, resolution: int) -> jax.Array:
    """The room as our camera sees it, in grey levels: one channel, the mean of red, green and blue."""
    rgb = ROOM.sense(room, pose, resolution)
    return jnp.round(rgb.astype(jnp.float32).mean(-1, keepdims=True)).astype(jnp.uint8)


register("world", "my_world")(
    World(
        sample=ROOM.sample,
        sense=grey,
        channels=1,
        batched=ROOM.batched,
    )
)


@register("measure", "my_measure")
def my_measure(h: jax.Array, p: jax.Array, grid_m: jax.Array) -> dict[str, jax.Array]:
    """Pearson's correlation of h's pairwise distances with the sensor positions' (1 if h is p rotated and scaled)."""
    pairs = jnp.triu_indices(h.shape[0], 1)
    d_h = jnp.linalg.norm(h[:, None] - h[None], axis=-1)[pairs]
    d_p = jnp.linalg.norm(p[:, None] - p[None], axis=-1)[pairs]
    return {"distance_r": jnp.corrcoef(d_h, d_p)[0, 1]}


def absolute_error(f: Apply, b: Batch) -> jax.Array:
    """The prediction of s_t+1 from (m_t, s_t, m_t+1), its mean absolute error (the paper's is the squared error)."""
    return jnp.mean(jnp.abs(f.predict(b.m_t, b.s_t, b.m_tp1) - b.s_tp1))


register("objective", "my_objective")(Objective(absolute_error, doc="s_t+1 predicted, its mean absolute error"))
