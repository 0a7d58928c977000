"""The agent's body: an MJCF arm on a hopping base, and its forward model through MJX kinematics."""

from __future__ import annotations

import contextlib
import functools
import io

import jax
import jax.numpy as jnp
import mujoco

with contextlib.redirect_stdout(io.StringIO()):  # MJX prints its optional warp backend's absence to stdout
    from mujoco import mjx

from mjx_space.checks import check_last_dim, check_range, is_concrete
from mjx_space.config import MOTOR_INPUTS
from mjx_space.devices import shard_batch
from mjx_space.scene import EYE_HEIGHT, FOVY_DEG, PITCH, camera_xyaxes  # noqa: F401  (PITCH: part of the body's API)

SEGMENT = 0.5
N_MOTORS = 4

BODY_XML = f"""
<mujoco model="agent">
  <compiler angle="radian"/>
  <worldbody>
    <body name="base">
      <joint name="base_x" type="slide" axis="1 0 0"/>
      <joint name="base_y" type="slide" axis="0 1 0"/>
      <geom type="cylinder" size="0.2 0.05" pos="0 0 0.05" rgba="0.3 0.3 0.3 1"
            contype="0" conaffinity="0"/>
      <geom type="cylinder" fromto="0 0 0 0 0 {EYE_HEIGHT}" size="0.03" rgba="0.3 0.3 0.3 1"
            contype="0" conaffinity="0"/>
      <body name="segment1" pos="0 0 {EYE_HEIGHT}">
        <joint name="theta1" type="hinge" axis="0 0 1"/>
        <geom type="capsule" fromto="0 0 0 {SEGMENT} 0 0" size="0.03" rgba="0.8 0.3 0.2 1"
              contype="0" conaffinity="0"/>
        <body name="segment2" pos="{SEGMENT} 0 0">
          <joint name="theta2" type="hinge" axis="0 0 1"/>
          <geom type="capsule" fromto="0 0 0 {SEGMENT} 0 0" size="0.03" rgba="0.2 0.6 0.3 1"
                contype="0" conaffinity="0"/>
          <body name="segment3" pos="{SEGMENT} 0 0">
            <joint name="theta3" type="hinge" axis="0 0 1"/>
            <geom type="capsule" fromto="0 0 0 {SEGMENT} 0 0" size="0.03" rgba="0.2 0.3 0.8 1"
                  contype="0" conaffinity="0"/>
            <body name="wrist" pos="{SEGMENT} 0 0">
              <joint name="wrist" type="hinge" axis="0 0 1"/>
              <site name="sensor" size="0.04"/>
              <geom type="box" size="0.04 0.03 0.03" rgba="0.1 0.1 0.1 1" contype="0" conaffinity="0"/>
              <camera name="eye" fovy="{FOVY_DEG}" xyaxes="{camera_xyaxes()}"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


@functools.cache
def body_model() -> mujoco.MjModel:
    """The agent's MuJoCo model (cached: it never changes)."""
    return mujoco.MjModel.from_xml_string(BODY_XML)


@functools.cache
def _mjx_model() -> tuple[mjx.Model, mjx.Data]:
    """The MJX model and a data template, built eagerly even when first asked for inside a trace.

    They are placed on this process's first device: MJX's default (jax.devices()[0]) belongs to
    another process in a multi-process run.
    """
    with jax.ensure_compile_time_eval():
        device = jax.local_devices()[0]
        mx = mjx.put_model(body_model(), device=device)
        return mx, mjx.make_data(mx, device=device)


def motor_to_qpos(m: jax.Array, base_xy: jax.Array) -> jax.Array:
    """Joint positions for motor states m (..., 4) and base positions (..., 2).

    Relative joint angles are pi * m_1..m_3; m_4 is a distractor; the wrist turns by minus the
    sum of the three so that the camera keeps the base's orientation (yaw 0).
    """
    theta = jnp.pi * m[..., :3]
    wrist = -jnp.sum(theta, axis=-1, keepdims=True)
    base_xy = jnp.broadcast_to(base_xy, m.shape[:-1] + (2,))
    return jnp.concatenate([base_xy, theta, wrist], axis=-1)


def wrist_reading(m: jax.Array) -> jax.Array:
    """The compensating wrist's angle over pi, wrapped to [-1, 1): wrap(-(theta_1 + theta_2 + theta_3)) / pi.

    A periodic function of m_1..m_3 with jumps where their sum crosses an odd integer.
    """
    return jnp.mod(1.0 - jnp.sum(m[..., :3], axis=-1, keepdims=True), 2.0) - 1.0


def motor_features(m: jax.Array, motor_input: str = "reference") -> jax.Array:
    """What the encoder reads of motor states m (..., 4).

    "paper": m itself (the paper's 4-D motor state); "reference": the reference code's 5-D vector
    (m_1, m_2, m_3, wrist reading, m_4), see `wrist_reading`. Two variants of the wrist's reading,
    for studying it: "unwrapped", the same angle over pi without wrapping, -(m_1 + m_2 + m_3)
    (linear in m); "cos_sin", its cosine and sine (periodic and smooth; 6-D).
    """
    if motor_input == "paper":
        return m
    if motor_input == "reference":
        extra = wrist_reading(m)
    elif motor_input == "unwrapped":
        extra = -jnp.sum(m[..., :3], axis=-1, keepdims=True)
    elif motor_input == "cos_sin":
        angle = -jnp.pi * jnp.sum(m[..., :3], axis=-1, keepdims=True)
        extra = jnp.concatenate([jnp.cos(angle), jnp.sin(angle)], axis=-1)
    else:
        raise ValueError(f"motor_input: expected one of {MOTOR_INPUTS}, got {motor_input!r}")
    return jnp.concatenate([m[..., :3], extra, m[..., 3:]], axis=-1)


def _sensor_xy(qpos: jax.Array) -> jax.Array:
    mx, d = _mjx_model()
    d = d.replace(qpos=qpos)
    d = mjx.kinematics(mx, d)
    return d.site_xpos[0, :2]


@jax.jit
def _positions(qpos: jax.Array) -> jax.Array:
    return jax.vmap(_sensor_xy)(qpos)


def sensor_position(m: jax.Array, base_xy: jax.Array | tuple = (0.0, 0.0)) -> jax.Array:
    """World (x, y) of the camera for motor states m (..., 4) and base positions (..., 2), via MJX.

    Batched over any leading shape (m and base_xy broadcast); jit-able and vmappable. Called on
    concrete arrays, the batch is split over all devices.
    """
    check_last_dim("m", m, N_MOTORS, "motor states")
    check_last_dim("base_xy", base_xy, 2, "base positions (x, y)")
    check_range("m", m, -1.0, 1.0)
    m = jnp.asarray(m, jnp.float32)
    base_xy = jnp.asarray(base_xy, jnp.float32)
    batch = jnp.broadcast_shapes(m.shape[:-1], base_xy.shape[:-1])
    m = jnp.broadcast_to(m, batch + (N_MOTORS,))
    qpos = motor_to_qpos(m, jnp.broadcast_to(base_xy, batch + (2,)))
    flat = qpos.reshape(-1, qpos.shape[-1])
    out = shard_batch(_positions, flat, batch_argnums=(0,)) if is_concrete(flat) else _positions(flat)
    return out.reshape(batch + (2,))
