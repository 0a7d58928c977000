"""The "ether": a world without pictures, a smooth random sensory field of the sensor's pose, one per room.

Each of the 3 R^2 sensory values is an independent draw of a Gaussian process over the pose
embedded as (x, y, r cos(yaw), r sin(yaw)) (r = YAW_RADIUS, `body.pose_embedding`), with a squared-exponential kernel of
length LENGTH, approximated by N_FEATURES random Fourier features; the values are squashed into
uint8 so the network sees them as it sees images. Nearby poses give nearby sensations; rooms
(keys) give independent fields.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
from flax import struct

from mjx_space.checks import check_last_dim, check_positive_int
from mjx_space.motors import pose_embedding
from mjx_space.scene import SensorPose

N_FEATURES = 256
LENGTH = 0.5  # metres: the field's correlation length


@struct.dataclass
class Ether:
    """One room's field: frequencies w (F, 4), phases b (F,), weights a (F, dim_s)."""

    w: jax.Array
    b: jax.Array
    a: jax.Array


def sample_ether(key: jax.Array, dim_s: int = 768) -> Ether:
    """A field of dim_s values, pure in key."""
    check_positive_int("dim_s", dim_s)
    kw, kb, ka = jax.random.split(key, 3)
    w = jax.random.normal(kw, (N_FEATURES, 4)) / LENGTH
    b = jax.random.uniform(kb, (N_FEATURES,), minval=0.0, maxval=2 * jnp.pi)
    a = jax.random.normal(ka, (N_FEATURES, dim_s)) * jnp.sqrt(2.0 / N_FEATURES)
    return Ether(w, b, a)


def field(ether: Ether, eye_xy: jax.Array, yaw: jax.Array | None = None) -> jax.Array:
    """The field's unit-variance values (..., dim_s) at the poses: sum_k a_k cos(w_k . pose + b_k)."""
    eye_xy = jnp.asarray(eye_xy, jnp.float32)
    x = pose_embedding(eye_xy, jnp.zeros(eye_xy.shape[:-1]) if yaw is None else yaw)
    return jnp.cos(x @ ether.w.T + ether.b) @ ether.a


def sense(ether: Ether, eye_xy, yaw: jax.Array | None = None, resolution: int = 16) -> jax.Array:
    """What the agent senses at eyes (a SensorPose without heights, or (..., 2) turned by yaw): uint8 (..., R, R, 3)
    like an image; dim_s must be 3 R^2. The field is a function of (x, y) and the yaw: a sensor moving in 3-D needs the
    room."""
    if isinstance(eye_xy, SensorPose):
        if eye_xy.z is not None:
            raise ValueError(
                "the ether is a field over (x, y) and the yaw: a sensor that moves in 3-D needs world room"
            )
        eye_xy, yaw = eye_xy.xy, eye_xy.yaw
    check_last_dim("eye_xy", eye_xy, 2, "eye positions (x, y)")
    if ether.a.shape[-1] != 3 * resolution**2:
        raise ValueError(f"resolution: the field has {ether.a.shape[-1]} values, not 3 * {resolution}^2")
    v = 127.5 * (1.0 + jnp.tanh(0.5 * field(ether, eye_xy, yaw)))
    s = jnp.clip(jnp.round(v), 0, 255).astype(jnp.uint8)
    return s.reshape(s.shape[:-1] + (resolution, resolution, 3))
