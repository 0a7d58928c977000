"""A depth camera: the rooms as they are, each pixel the distance along its ray (0-8 m as 0-255), one channel."""

import jax.numpy as jnp

from mjx_space.camera import render_depth
from mjx_space.plugins import register
from mjx_space.room import sample_room
from mjx_space.types import World


def sense(room, pose, resolution):
    depth = render_depth(room, pose, resolution=resolution)
    return jnp.clip(jnp.round(255.0 * depth / 8.0), 0, 255).astype(jnp.uint8)[..., None]


register("world", "depth")(World(sample=lambda key, spec: sample_room(key, style=spec.style), sense=sense, channels=1))
