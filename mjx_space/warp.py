"""A world that can refute the claim: the sensor senses at W(x) instead of x, x the eye's position in the room.

W turns the disc inscribed in the room's walls about its centre by an angle that falls from `warp` radians at the
centre to 0 at the walls, (1 - r / R)^2 of it at radius r: a smooth bijection of the room onto itself (each circle
about the centre turned into itself, identity beyond R), strong where the arm reaches and not affine. The room renders
from W(x) and the ether's field is read at W(x); the arm, the motors and p stay as they are. If h encodes the space the
agent moves in, it stays affine in p; if it encodes the geometry of its sensations, it follows W (docs/controls.md).
"""

from __future__ import annotations

import jax.numpy as jnp

from mjx_space.room import HALF_SIZE

RADIUS = HALF_SIZE  # metres: the disc W turns, the largest inside the walls
MEASURES = {
    "D0_warp": "D0 of h against W(p), the warped positions on the evaluation grid (base at the centre)",
    "D10_warp": "D10 of h against W(p)",
}


def swirl(xy: jnp.ndarray, strength: float) -> jnp.ndarray:
    """W(xy) for world positions (..., 2): turned about the room's centre by strength * (1 - r / RADIUS)^2 radians
    inside RADIUS, unchanged beyond."""
    r = jnp.linalg.norm(xy, axis=-1)
    angle = strength * jnp.square(jnp.clip(1.0 - r / RADIUS, 0.0, 1.0))
    c, s = jnp.cos(angle), jnp.sin(angle)
    x, y = xy[..., 0], xy[..., 1]
    return jnp.stack([c * x - s * y, s * x + c * y], -1)


def warp_positions(p: jnp.ndarray, strength: float) -> jnp.ndarray:
    """p (n, 2 or 3) with its (x, y) warped (a height, where p has one, kept)."""
    return jnp.concatenate([swirl(p[..., :2], strength), p[..., 2:]], -1)
