"""The body's description and what the encoder reads of a motor state: pure JAX, no simulator.

The network (`mjx_space.model`) needs the body's motor layout and the motor features, not its
kinematics: keeping them here lets the model be imported without MuJoCo or MJX.
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp

from mjx_space.config import CAMERA_YAWS, MOTOR_INPUTS

REACH = 1.5  # metres: the arm's length, whatever its number of segments
YAW_RADIUS = 0.5  # metres: in a pose's embedding, a turn counts as a move on a circle of this radius


@dataclasses.dataclass(frozen=True)
class Body:
    """The agent's body: n_joints arm segments of REACH / n_joints, n_distractors motors that change nothing,
    and the camera's yaw: "fixed" (a wrist joint compensates the arm's turn) or "motor" (one more
    motor drives the wrist, so the camera turns with the arm).

    Motor states are laid out (m_1..m_n_joints, [m_wrist], distractors...), each in [-1, 1].
    """

    n_joints: int = 3
    n_distractors: int = 1
    camera_yaw: str = "fixed"

    def __post_init__(self):
        if not (isinstance(self.n_joints, int) and self.n_joints >= 1):
            raise ValueError(f"n_joints: expected an integer >= 1, got {self.n_joints!r}")
        if not (isinstance(self.n_distractors, int) and self.n_distractors >= 0):
            raise ValueError(f"n_distractors: expected an integer >= 0, got {self.n_distractors!r}")
        if self.camera_yaw not in CAMERA_YAWS:
            raise ValueError(f"camera_yaw: expected one of {CAMERA_YAWS}, got {self.camera_yaw!r}")

    @classmethod
    def of(cls, cfg) -> Body:
        """The body of a Config."""
        return cls(cfg.n_joints, cfg.n_distractors, cfg.camera_yaw)

    @property
    def turns(self) -> bool:
        """Whether the camera turns (camera_yaw "motor")."""
        return self.camera_yaw == "motor"

    @property
    def n_motors(self) -> int:
        """The motor state's dimension: joints, the wrist's motor if it has one, distractors."""
        return self.n_joints + int(self.turns) + self.n_distractors

    @property
    def segment(self) -> float:
        """Each segment's length: the reach stays REACH whatever the number of joints."""
        return REACH / self.n_joints


DEFAULT = Body()
N_MOTORS = DEFAULT.n_motors  # the default body's motor count (4)
SEGMENT = DEFAULT.segment


def wrist_angle(m: jax.Array, body: Body = DEFAULT) -> jax.Array:
    """The wrist's joint angle (..., 1): minus the arm's summed angle ("fixed"), or pi * m_wrist ("motor")."""
    n = body.n_joints
    if body.turns:
        return jnp.pi * m[..., n : n + 1]
    return -jnp.pi * jnp.sum(m[..., :n], axis=-1, keepdims=True)


def wrist_reading(m: jax.Array, body: Body = DEFAULT) -> jax.Array:
    """The wrist's angle over pi, wrapped to [-1, 1); for the fixed camera wrap(-(theta_1 + ... + theta_n)) / pi.

    For the fixed camera a periodic function of m_1..m_n with jumps where their sum crosses an odd
    integer; for the motor-driven one it is m_wrist itself.
    """
    if body.turns:
        return m[..., body.n_joints : body.n_joints + 1]
    return jnp.mod(1.0 - jnp.sum(m[..., : body.n_joints], axis=-1, keepdims=True), 2.0) - 1.0


def motor_features(m: jax.Array, motor_input: str = "reference", body: Body = DEFAULT) -> jax.Array:
    """What the encoder reads of motor states m (..., n_motors).

    "paper": m itself (the paper's motor state, 4-D by default); "reference": the reference code's
    joint readings (m_1..m_n, the wrist's reading, the distractors: 5-D by default), see
    `wrist_reading`. Two variants of the wrist's reading, for studying it: "unwrapped", the wrist's
    angle over pi without wrapping (linear in m); "cos_sin", its cosine and sine (periodic, smooth).
    With a motor-driven wrist, its motor is replaced by the reading.
    """
    n = body.n_joints
    if motor_input == "paper":
        return m
    if motor_input == "reference":
        extra = wrist_reading(m, body)
    elif motor_input == "unwrapped":
        extra = m[..., n : n + 1] if body.turns else -jnp.sum(m[..., :n], axis=-1, keepdims=True)
    elif motor_input == "cos_sin":
        angle = wrist_angle(m, body)
        extra = jnp.concatenate([jnp.cos(angle), jnp.sin(angle)], axis=-1)
    else:
        raise ValueError(f"motor_input: expected one of {MOTOR_INPUTS}, got {motor_input!r}")
    return jnp.concatenate([m[..., :n], extra, m[..., n + int(body.turns):]], axis=-1)


def pose_embedding(xy: jax.Array, yaw: jax.Array) -> jax.Array:
    """Poses (..., 2) and (...) embedded as (x, y, r cos(yaw), r sin(yaw)), r = YAW_RADIUS: a flat chart of the turning camera."""
    return jnp.concatenate([xy, YAW_RADIUS * jnp.stack([jnp.cos(yaw), jnp.sin(yaw)], -1)], -1)
