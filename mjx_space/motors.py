"""The body's description and what the encoder reads of a motor state: pure JAX, no simulator.

The network (`mjx_space.model`) needs the body's motor layout and the motor features, not its
kinematics: keeping them here lets the model be imported without MuJoCo or MJX.
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp

from mjx_space.choices import ARMS, CAMERA_YAWS, LIFT_MAX, MOTOR_INPUTS

REACH = 1.5  # metres: the arm's length, whatever its number of segments
YAW_RADIUS = 0.5  # metres: in a pose's embedding, a turn counts as a move on a circle of this radius


SHOULDER = 1.45  # metres: the vertical arm's shoulder, midway between the objects' tops (0.9) and the walls' (2.0)
PITCH_RANGE = 1.0  # radians: each pitch joint of the vertical arm moves in [-PITCH_RANGE, PITCH_RANGE]


@dataclasses.dataclass(frozen=True)
class MjcfBody:
    """A body read from an MJCF file: the sensor (a site or a body) and the joints the motors drive.

    Motors map [-1, 1] onto each joint's range (`ranges` overrides the file's, one (low, high) per joint);
    the other joints stay at the model's qpos0. The model's world frame stands on the base, raised by
    `height` metres. Checked against MuJoCo by `body.check_body`.
    """

    mjcf: str
    sensor: str
    joints: tuple[str, ...]
    ranges: tuple[tuple[float, float], ...] | None = None
    height: float = 0.0


@dataclasses.dataclass(frozen=True)
class Body:
    """The agent's body: an arm of n_joints segments (REACH in all), n_distractors motors that change nothing, the
    camera's yaw.

    arm "planar": hinges about the vertical, segments of REACH / n_joints at EYE_HEIGHT; with lift L > 0,
    one more motor slides the sensor vertically by L m_lift. arm "vertical": a yaw shoulder at SHOULDER
    with a horizontal link of 2/3 REACH, then n_joints - 1 pitch joints (each in +-PITCH_RANGE) with links
    sharing the last third: the sensor moves in 3-D. camera_yaw "fixed" (world-fixed orientation; a wrist
    compensates the arm's turn) or "motor" (one more motor turns the camera; planar arm only). `mjcf`:
    a body from a file instead (`MjcfBody`); its motors are its joints', then the distractors.

    Motor states are laid out (m_1..m_n_joints, [m_wrist], [m_lift], distractors...), each in [-1, 1].
    """

    n_joints: int = 3
    n_distractors: int = 1
    camera_yaw: str = "fixed"
    arm: str = "planar"
    lift: float = 0.0
    mjcf: MjcfBody | None = None

    def __post_init__(self):
        if not (isinstance(self.n_joints, int) and self.n_joints >= 1):
            raise ValueError(f"n_joints: expected an integer >= 1, got {self.n_joints!r}")
        if not (isinstance(self.n_distractors, int) and self.n_distractors >= 0):
            raise ValueError(f"n_distractors: expected an integer >= 0, got {self.n_distractors!r}")
        if self.camera_yaw not in CAMERA_YAWS:
            raise ValueError(f"camera_yaw: expected one of {CAMERA_YAWS}, got {self.camera_yaw!r}")
        if self.arm not in ARMS:
            raise ValueError(f"arm: expected one of {ARMS}, got {self.arm!r}")
        if not 0.0 <= self.lift < LIFT_MAX:
            raise ValueError(f"lift: expected metres in [0, {LIFT_MAX}), got {self.lift!r}")
        if self.arm == "vertical" and self.n_joints < 2:
            raise ValueError("arm vertical: expected n_joints >= 2 (a yaw shoulder and at least one pitch joint)")
        if self.turns and (self.arm != "planar" or self.mjcf is not None):
            raise ValueError("camera_yaw motor: only with the planar arm (the other bodies' cameras are world-fixed)")
        if self.lift and (self.arm != "planar" or self.mjcf is not None):
            raise ValueError("lift: only with the planar arm")

    @classmethod
    def of(cls, cfg) -> Body:
        """The body of a Config."""
        mjcf = None
        if cfg.body is not None:
            b = cfg.body
            ranges = None if b.ranges is None else tuple(tuple(float(v) for v in r) for r in b.ranges)
            mjcf = MjcfBody(str(b.mjcf), b.sensor, tuple(b.joints), ranges, float(b.height))
        return cls(cfg.n_joints, cfg.n_distractors, cfg.camera_yaw, cfg.arm, float(cfg.lift), mjcf)

    @property
    def turns(self) -> bool:
        """Whether the camera turns (camera_yaw "motor")."""
        return self.camera_yaw == "motor"

    @property
    def lifts(self) -> bool:
        """Whether a motor slides the sensor vertically."""
        return self.lift > 0

    @property
    def dim_p(self) -> int:
        """The sensor's egocentric position's dimension: 2 for the planar arm without a lift, else 3."""
        return 2 if self.arm == "planar" and not self.lifts and self.mjcf is None else 3

    @property
    def n_arm(self) -> int:
        """The motors that drive joints: the arm's (or the file's), the wrist's, the lift's."""
        if self.mjcf is not None:
            return len(self.mjcf.joints)
        return self.n_joints + int(self.turns) + int(self.lifts)

    @property
    def n_motors(self) -> int:
        """The motor state's dimension: joints, the wrist's motor if it has one, the lift's, distractors."""
        return self.n_arm + self.n_distractors

    @property
    def n_yaw(self) -> int:
        """The joints turning about the vertical that a fixed camera's wrist compensates (0 for a file's body)."""
        return 0 if self.mjcf is not None else self.n_joints if self.arm == "planar" else 1

    @property
    def segment(self) -> float:
        """Each segment's length (planar arm): the reach stays REACH whatever the number of joints."""
        return REACH / self.n_joints

    @property
    def links(self) -> tuple[float, ...]:
        """The link lengths, metres: REACH / n_joints each (planar), or 2/3 REACH and the rest shared (vertical)."""
        if self.arm == "planar":
            return (self.segment,) * self.n_joints
        return (2 * REACH / 3,) + (REACH / 3 / (self.n_joints - 1),) * (self.n_joints - 1)


DEFAULT = Body()
N_MOTORS = DEFAULT.n_motors  # the default body's motor count (4)
SEGMENT = DEFAULT.segment


def wrist_angle(m: jax.Array, body: Body = DEFAULT) -> jax.Array:
    """The wrist's joint angle (..., 1): minus the arm's summed angle ("fixed"), or pi * m_wrist ("motor")."""
    n = body.n_joints
    if body.turns:
        return jnp.pi * m[..., n : n + 1]
    return -jnp.pi * jnp.sum(m[..., : body.n_yaw], axis=-1, keepdims=True)


def wrist_reading(m: jax.Array, body: Body = DEFAULT) -> jax.Array:
    """The wrist's angle over pi, wrapped to [-1, 1); for the fixed camera wrap(-(theta_1 + ... + theta_n)) / pi.

    For the fixed camera a periodic function of m_1..m_n with jumps where their sum crosses an odd
    integer; for the motor-driven one it is m_wrist itself.
    """
    if body.turns:
        return m[..., body.n_joints : body.n_joints + 1]
    return jnp.mod(1.0 - jnp.sum(m[..., : body.n_yaw], axis=-1, keepdims=True), 2.0) - 1.0


def motor_features(m: jax.Array, motor_input: str = "reference", body: Body = DEFAULT) -> jax.Array:
    """What the encoder reads of motor states m (..., n_motors).

    "paper": m itself (the paper's motor state, 4-D by default); "reference": the reference code's joint readings
    (m_1..m_n, the wrist's reading, the distractors: 5-D by default), see `wrist_reading`. Two variants of the wrist's
    reading, for studying it: "unwrapped", the wrist's angle over pi without wrapping (linear in m); "cos_sin", its
    cosine and sine (periodic, smooth). With a motor-driven wrist, its motor is replaced by the reading. A file's body
    has no compensating wrist: every input is m."""
    n = body.n_joints
    if motor_input not in MOTOR_INPUTS:
        raise ValueError(f"motor_input: expected one of {MOTOR_INPUTS}, got {motor_input!r}")
    if motor_input == "paper" or body.mjcf is not None:
        return m
    if motor_input == "reference":
        extra = wrist_reading(m, body)
    elif motor_input == "unwrapped":
        extra = m[..., n : n + 1] if body.turns else -jnp.sum(m[..., : body.n_yaw], axis=-1, keepdims=True)
    elif motor_input == "cos_sin":
        angle = wrist_angle(m, body)
        extra = jnp.concatenate([jnp.cos(angle), jnp.sin(angle)], axis=-1)
    else:
        raise ValueError(f"motor_input: expected one of {MOTOR_INPUTS}, got {motor_input!r}")
    return jnp.concatenate([m[..., :n], extra, m[..., n + int(body.turns) :]], axis=-1)


def pose_embedding(xy: jax.Array, yaw: jax.Array) -> jax.Array:
    """Poses (..., 2) and (...) embedded as (x, y, r cos(yaw), r sin(yaw)), r = YAW_RADIUS: a flat chart of the turning
    camera."""
    return jnp.concatenate([xy, YAW_RADIUS * jnp.stack([jnp.cos(yaw), jnp.sin(yaw)], -1)], -1)
