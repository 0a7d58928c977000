"""The agent's body: an MJCF arm on a hopping base, and its forward model through MJX kinematics."""

from __future__ import annotations

import contextlib
import functools
import importlib.resources
import io
from pathlib import Path

import jax
import jax.numpy as jnp
import mujoco
import numpy as np

with contextlib.redirect_stdout(io.StringIO()):  # MJX prints its optional warp backend's absence to stdout
    from mujoco import mjx

from mjx_space.checks import check_last_dim, check_range
from mjx_space.choices import ConfigError
from mjx_space.motors import (  # noqa: F401  (the body's API: its description and motor features live in motors)
    DEFAULT,
    N_MOTORS,
    PITCH_RANGE,
    REACH,
    SEGMENT,
    SHOULDER,
    YAW_RADIUS,
    Body,
    MjcfBody,
    motor_features,
    pose_embedding,
    wrist_angle,
    wrist_reading,
)
from mjx_space.room import HALF_SIZE
from mjx_space.scene import (
    EYE_HEIGHT,
    FOVY_DEG,
    OBJECT_TOP,
    PITCH,  # noqa: F401  (the camera's pitch: the body's API)
    WALL_TOP,
    SensorPose,
    camera_xyaxes,
)  # noqa: F401  (PITCH: API)

_COLOURS = ((0.8, 0.3, 0.2), (0.2, 0.6, 0.3), (0.2, 0.3, 0.8), (0.8, 0.7, 0.2), (0.6, 0.2, 0.7), (0.2, 0.7, 0.7))


def body_spec(body: Body = DEFAULT) -> mujoco.MjSpec:
    """The body as a MuJoCo spec: a base sliding in x and y, the arm's joints nested, the wrist and its camera (or the
    file's)."""
    if body.mjcf is not None:
        return _file_spec(body.mjcf)
    spec = mujoco.MjSpec()
    spec.modelname = "agent"
    spec.compiler.degree = False
    look = {"contype": 0, "conaffinity": 0}
    planar = body.arm == "planar"
    top = EYE_HEIGHT if planar else SHOULDER
    base = spec.worldbody.add_body(name="base")
    for name, axis in (("base_x", [1, 0, 0]), ("base_y", [0, 1, 0])):
        base.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_SLIDE, axis=axis)
    base.add_geom(
        type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[0.2, 0.05, 0], pos=[0, 0, 0.05], rgba=[0.3, 0.3, 0.3, 1], **look
    )
    base.add_geom(
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[0.03, 0, 0],
        fromto=[0, 0, 0, 0, 0, top],
        rgba=[0.3, 0.3, 0.3, 1],
        **look,
    )
    parent, links = base, body.links
    for k, length in enumerate(links, 1):
        segment = parent.add_body(name=f"segment{k}", pos=[0, 0, top] if k == 1 else [links[k - 2], 0, 0])
        joint = segment.add_joint(
            name=f"theta{k}", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1] if planar or k == 1 else [0, 1, 0]
        )
        if not planar and k > 1:
            joint.limited, joint.range = mujoco.mjtLimited.mjLIMITED_TRUE, [-PITCH_RANGE, PITCH_RANGE]
        segment.add_geom(
            type=mujoco.mjtGeom.mjGEOM_CAPSULE,
            size=[0.03, 0, 0],
            fromto=[0, 0, 0, length, 0, 0],
            rgba=[*_COLOURS[(k - 1) % len(_COLOURS)], 1],
            **look,
        )
        parent = segment
    end = [links[-1], 0, 0]
    if body.lifts:
        parent = parent.add_body(name="lift", pos=end)
        slide = parent.add_joint(name="lift", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 0, 1])
        slide.limited, slide.range = mujoco.mjtLimited.mjLIMITED_TRUE, [-body.lift, body.lift]
        parent.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[0.02, body.lift, 0], rgba=[0.5, 0.5, 0.5, 1], **look)
        end = [0, 0, 0]
    wrist = parent.add_body(name="wrist", pos=end)
    if planar:
        wrist.add_joint(name="wrist", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1])
    wrist.add_site(name="sensor", size=[0.04, 0, 0])
    wrist.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.04, 0.03, 0.03], rgba=[0.1, 0.1, 0.1, 1], **look)
    eye = wrist.add_camera(name="eye", fovy=FOVY_DEG)
    if not planar:
        eye.mode = mujoco.mjtCamLight.mjCAMLIGHT_TRACK  # world-fixed orientation: the pitch joints do not turn it
    eye.alt.type = mujoco.mjtOrientation.mjORIENTATION_XYAXES
    eye.alt.xyaxes = [float(v) for v in camera_xyaxes().split()]
    return spec


PACKAGE = "package:"


def mjcf_path(name: str) -> Path:
    """The file an MJCF name means: a path, or `package:PKG/PATH` inside an installed Python package (a robot model a
    wheel ships)."""
    if not name.startswith(PACKAGE):
        return Path(name)
    package, _, inner = name.removeprefix(PACKAGE).partition("/")
    try:
        return Path(str(importlib.resources.files(package) / inner))
    except ModuleNotFoundError:
        hint = " (pip install 'mjx_space[robots]')" if package == "dm_control" else ""
        raise ConfigError(f"body: mjcf {name}: the package {package} is not installed{hint}") from None


def _file_spec(mjcf: MjcfBody) -> mujoco.MjSpec:
    """A file's spec, with its named sensor and joints checked (ConfigError naming what is missing or unsupported)."""
    path = mjcf_path(mjcf.mjcf)
    if not path.is_file():
        raise ConfigError(f"body: mjcf {mjcf.mjcf}: no such file")
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except Exception as e:  # MuJoCo raises ValueError for XML and compile errors, with its own message
        raise ConfigError(f"body: mjcf {mjcf.mjcf}: MuJoCo cannot read it ({_one_line(e)})") from None
    if spec.site(mjcf.sensor) is None and spec.body(mjcf.sensor) is None:
        sites = [x.name for x in spec.sites if x.name]
        bodies = [x.name for x in spec.bodies if x.name and x.name != "world"]
        raise ConfigError(
            f"body: sensor '{mjcf.sensor}' is neither a site nor a body of {mjcf.mjcf} "
            f"(sites: {', '.join(sites) or 'none'}; bodies: {', '.join(bodies) or 'none'})"
        )
    if twice := sorted({name for name in mjcf.joints if mjcf.joints.count(name) > 1}):
        raise ConfigError(f"body: joint '{twice[0]}' is listed twice in joints (one motor per joint)")
    for name in mjcf.joints:
        joint = spec.joint(name)
        if joint is None:
            raise ConfigError(
                f"body: joint '{name}' is not in {mjcf.mjcf} (joints: {', '.join(j.name for j in spec.joints)})"
            )
        if joint.type not in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE):
            raise ConfigError(
                f"body: joint '{name}' is a {joint.type.name.removeprefix('mjJNT_').lower()} joint (hinge and slide"
                " only)"
            )
    for geom in spec.geoms:  # kinematics only: no contacts, so that MJX takes any pair of geom types
        geom.contype, geom.conaffinity = 0, 0
    for pair in list(spec.pairs):
        spec.delete(pair)
    try:
        spec.copy().compile()
    except Exception as e:  # what MuJoCo reads but cannot compile: a moving body without mass, a missing mesh file
        raise ConfigError(f"body: mjcf {mjcf.mjcf}: MuJoCo cannot compile it ({_one_line(e)})") from None
    return spec


def _one_line(e: Exception) -> str:
    """MuJoCo's message in one line, its element and line number kept."""
    return "; ".join(line.strip() for line in str(e).splitlines() if line.strip()) or type(e).__name__


@functools.cache
def _file_layout(body: Body) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, str, int]:
    """A file's body: qpos0, the motors' qpos addresses, their ranges (low, high), the sensor's kind and index."""
    model, mjcf = body_model(body), body.mjcf
    adr, low, high = [], [], []
    for k, name in enumerate(mjcf.joints):
        j = model.joint(name)
        if mjcf.ranges is not None:
            lo, hi = mjcf.ranges[k]
        elif model.jnt_limited[j.id]:
            lo, hi = model.jnt_range[j.id]
        elif model.jnt_type[j.id] == mujoco.mjtJoint.mjJNT_HINGE:
            lo, hi = -np.pi, np.pi
        else:
            raise ConfigError(f"body: slide joint '{name}' has no range: give one in ranges")
        adr.append(int(model.jnt_qposadr[j.id]))
        low.append(lo)
        high.append(hi)
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, mjcf.sensor)
    kind, index = (
        ("site", site) if site >= 0 else ("body", mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, mjcf.sensor))
    )
    f32 = functools.partial(np.asarray, dtype=np.float32)
    return f32(model.qpos0), np.asarray(adr), f32(low), f32(high), kind, index


def body_xml(body: Body = DEFAULT) -> str:
    """The MJCF of a body (MuJoCo's own writing of `body_spec`), to read or to open in `python -m mujoco.viewer`."""
    return body_spec(body).to_xml()


@functools.cache
def body_model(body: Body = DEFAULT) -> mujoco.MjModel:
    """The agent's MuJoCo model (cached per body), compiled from `body_spec`."""
    return body_spec(body).compile()


@functools.cache
def _mjx_model(body: Body = DEFAULT) -> tuple[mjx.Model, mjx.Data]:
    """The MJX model and a data template, built eagerly even when first asked for inside a trace.

    They are placed on this process's first device: MJX's default (jax.devices()[0]) belongs to
    another process in a multi-process run.
    """
    with jax.ensure_compile_time_eval():
        device = jax.local_devices()[0]
        mx = mjx.put_model(body_model(body), device=device)
        return mx, mjx.make_data(mx, device=device)


def motor_to_qpos(m: jax.Array, base_xy: jax.Array, body: Body = DEFAULT) -> jax.Array:
    """Joint positions for motor states m (..., n_motors) and base positions (..., 2).

    Planar arm: relative joint angles pi * m_1..m_n, the lift's slide lift * m_lift, the wrist turning by minus the sum
    of the arm's angles so that the camera keeps the base's orientation (yaw 0), or by pi * m_wrist. Vertical arm: the
    shoulder's yaw pi * m_1, the pitches PITCH_RANGE * m_2..m_n. A file's body: each motor's [-1, 1] onto its joint's
    range, the other joints at qpos0, no base (it is added to the sensor's position). Distractors drive nothing."""
    if body.mjcf is not None:
        qpos0, adr, low, high, _, _ = _file_layout(body)
        q = low + (m[..., : body.n_arm] + 1.0) * (0.5 * (high - low))
        return jnp.broadcast_to(jnp.asarray(qpos0), m.shape[:-1] + qpos0.shape).at[..., adr].set(q)
    n = body.n_joints
    base_xy = jnp.broadcast_to(base_xy, m.shape[:-1] + (2,))
    if body.arm == "vertical":
        return jnp.concatenate([base_xy, jnp.pi * m[..., :1], PITCH_RANGE * m[..., 1:n]], axis=-1)
    theta = jnp.pi * m[..., :n]
    wrist = jnp.pi * m[..., n : n + 1] if body.turns else -jnp.sum(theta, axis=-1, keepdims=True)
    lift = [body.lift * m[..., n + int(body.turns) :][..., :1]] if body.lifts else []
    return jnp.concatenate([base_xy, theta, *lift, wrist], axis=-1)


def _sensor_xy(qpos: jax.Array, body: Body) -> jax.Array:
    mx, d = _mjx_model(body)
    d = d.replace(qpos=qpos)
    d = mjx.kinematics(mx, d)
    return d.site_xpos[0, :2]


def _sensor_xyz(qpos: jax.Array, body: Body) -> jax.Array:
    """The sensor's (x, y, z): the arm's site, or a file's site or body raised by its height."""
    mx, d = _mjx_model(body)
    d = mjx.kinematics(mx, d.replace(qpos=qpos))
    if body.mjcf is None:
        return d.site_xpos[0]
    _, _, _, _, kind, index = _file_layout(body)
    xyz = d.site_xpos[index] if kind == "site" else d.xpos[index]
    return xyz + jnp.array([0.0, 0.0, body.mjcf.height], jnp.float32)


def _sensor_pose(qpos: jax.Array, body: Body) -> jax.Array:
    """(x, y, yaw): the site's position and the heading of its x axis (the camera's forward, level)."""
    mx, d = _mjx_model(body)
    d = mjx.kinematics(mx, d.replace(qpos=qpos))
    rot = d.site_xmat[0].reshape(3, 3)
    return jnp.concatenate([d.site_xpos[0, :2], jnp.arctan2(rot[1:2, 0], rot[0:1, 0])])


@functools.partial(jax.jit, static_argnames=("body", "pose"))
def _positions(qpos: jax.Array, body: Body = DEFAULT, pose: bool = False) -> jax.Array:
    if pose:
        return jax.vmap(lambda q: _sensor_pose(q, body))(qpos)
    return jax.vmap(lambda q: _sensor_xy(q, body) if body.dim_p == 2 else _sensor_xyz(q, body))(qpos)


def _kinematics(m, base_xy, body: Body, pose: bool) -> jax.Array:
    check_last_dim("m", m, body.n_motors, "motor states")
    check_last_dim("base_xy", base_xy, 2, "base positions (x, y)")
    check_range("m", m, -1.0, 1.0)
    m = jnp.asarray(m, jnp.float32)
    base_xy = jnp.asarray(base_xy, jnp.float32)
    batch = jnp.broadcast_shapes(m.shape[:-1], base_xy.shape[:-1])
    m = jnp.broadcast_to(m, batch + (body.n_motors,))
    base_xy = jnp.broadcast_to(base_xy, batch + (2,))
    if body.mjcf is not None:
        qpos = motor_to_qpos(m, base_xy, body)
        out = _positions(qpos.reshape(-1, qpos.shape[-1]), body=body, pose=pose).reshape(batch + (3,))
        return out.at[..., :2].add(base_xy)
    qpos = motor_to_qpos(m, base_xy, body)
    flat = qpos.reshape(-1, qpos.shape[-1])
    run = functools.partial(_positions, body=body, pose=pose)
    out = run(flat)
    return out.reshape(batch + out.shape[-1:])


def sensor_position(m: jax.Array, base_xy: jax.Array | tuple = (0.0, 0.0), body: Body = DEFAULT) -> jax.Array:
    """World position of the camera for motor states m (..., n_motors) and base positions (..., 2), via MJX:
    (x, y) for the planar arm without a lift (its height is EYE_HEIGHT), (x, y, z) for every body that moves it in 3-D.

    Batched over any leading shape (m and base_xy broadcast); jit-able and vmappable; one device
    (`devices.over_batch(sensor_position)(m)` splits a batch over every core).
    """
    return _kinematics(m, base_xy, body, pose=False)


def sensor_pose(m: jax.Array, base_xy: jax.Array | tuple = (0.0, 0.0), body: Body = DEFAULT) -> jax.Array:
    """World (x, y, yaw) of the camera, yaw in (-pi, pi] from MJX's frame (0 for the fixed camera), as
    `sensor_position`."""
    if body.dim_p == 3:
        raise ValueError("sensor_pose: the turning camera is the planar arm's; use sensor_position for a body in 3-D")
    return _kinematics(m, base_xy, body, pose=True)


def sensor(m: jax.Array, base_xy: jax.Array | tuple = (0.0, 0.0), body: Body = DEFAULT) -> SensorPose:
    """The camera's SensorPose for motor states m and base positions: what the camera reads (heights and yaws only where
    the body has them)."""
    if body.turns:
        pose = sensor_pose(m, base_xy, body)
        return SensorPose(pose[..., :2], None, pose[..., 2])
    p = sensor_position(m, base_xy, body)
    return SensorPose(p[..., :2], p[..., 2] if body.dim_p == 3 else None, None)


def check_body(body: Body, grid_m: jax.Array, hop: float, hop_z: float = 0.0) -> tuple[str, ...]:
    """ConfigError (one line) when the body's workspace leaves the room: which share of the grid's sensor positions
    does.

    With hops of up to `hop` in x and y and `hop_z` in z, every eye must stay inside the walls and
    between the objects' tops and the walls' (a sensor among the objects would be inside them). Returns the names of
    the joints that never move the sensor (the camera's orientation is world-fixed in 3-D, so a wrist roll moves
    nothing it sees): motors the agent has but that change nothing, as distractors do; the caller warns of them.
    """
    p = np.asarray(sensor_position(grid_m, jnp.zeros(2), body))
    still: list[str] = []
    if body.mjcf is not None:
        m = np.asarray(grid_m)[:: max(1, len(grid_m) // 64)]
        at = np.asarray(sensor_position(m, jnp.zeros(2), body))
        for k, name in enumerate(body.mjcf.joints):
            moved = m.copy()
            moved[:, k] = np.where(m[:, k] > 0, m[:, k] - 0.5, m[:, k] + 0.5)
            if np.abs(np.asarray(sensor_position(moved, jnp.zeros(2), body)) - at).max() < 1e-6:
                still.append(name)
    xy_lim = HALF_SIZE - hop - 1e-3
    out = np.any(np.abs(p[:, :2]) > xy_lim, axis=1)
    z = p[:, 2] if p.shape[1] == 3 else np.full(len(p), EYE_HEIGHT)
    out |= (z - hop_z <= OBJECT_TOP) | (z + hop_z >= WALL_TOP)
    if out.any():
        raise ConfigError(
            f"body: {out.mean():.1%} of the evaluation grid's sensor positions leave the room (|x| or |y| over "
            f"{xy_lim:.2f} m, or z outside ({OBJECT_TOP + hop_z:.2f}, {WALL_TOP - hop_z:.2f}) m; z spans "
            f"{z.min():.2f}..{z.max():.2f} m): limit the joints' ranges or set the body's height"
        )
    return tuple(still)
