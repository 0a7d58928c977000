"""A room as MuJoCo's MJCF (`room_to_mjcf`, `room_spec`): the same geometry and colours for MuJoCo's own renderer, the
independent check of our camera (`tests/test_camera.py`) and a room a user can open in MuJoCo's viewer. Apart from
`room`, so that what samples and renders rooms in JAX imports no simulator."""

from __future__ import annotations

import jax
import mujoco
import numpy as np

from mjx_space.room import HALF_SIZE, KINDS, WALL_HEIGHT, Room
from mjx_space.scene import AMBIENT, DIFFUSE, EYE_HEIGHT, FOVY_DEG, LIGHT_DIR, SPECULAR, camera_xyaxes


def _quat(yaw: float, lying: bool) -> np.ndarray:
    """The quaternion of a geom turned by yaw about z; a capsule (lying) first turns its local z onto x."""
    q = np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])
    if lying:
        out = np.zeros(4)
        mujoco.mju_mulQuat(out, q, np.array([np.cos(np.pi / 4), 0.0, np.sin(np.pi / 4), 0.0]))
        q = out
    return q


def object_geom_name(slot: int) -> str:
    """The MJCF geom name of object slot `slot` (segmentation maps back through it)."""
    return f"object{slot}"


_GEOM = {
    "box": mujoco.mjtGeom.mjGEOM_BOX,
    "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
    "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE,
    "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
    "ellipsoid": mujoco.mjtGeom.mjGEOM_ELLIPSOID,
}


def room_spec(room: Room, camera_xy: tuple[float, float] = (0.0, 0.0)) -> mujoco.MjSpec:
    """The same room as a MuJoCo spec (floor, walls, objects, light) plus the agent's camera `eye`.

    Geometry matches the ray caster exactly; textures are MuJoCo's checker builtins in the room's colours (the reference
    look's fine detail is not drawn). The camera `eye` is the agent's (1.6 m, yaw 0, pitched down 0.62 rad, 70 deg
    fovy)."""
    r = jax.tree.map(np.asarray, room)
    if r.active.ndim != 1:
        raise ValueError(f"room: expected one room (not a batch), got active of shape {r.active.shape}")
    h, wh, t = HALF_SIZE, WALL_HEIGHT, 0.05
    spec = mujoco.MjSpec()
    spec.modelname = "room"
    spec.visual.quality.numslices, spec.visual.quality.numstacks, spec.visual.quality.shadowsize = 96, 48, 4096
    spec.visual.headlight.ambient = spec.visual.headlight.diffuse = spec.visual.headlight.specular = [0.0, 0.0, 0.0]
    spec.visual.global_.offwidth = spec.visual.global_.offheight = 1024
    n_tiles = 2 * h / float(r.floor_tile)
    for name, colours, repeat in (
        ("floor", r.floor_colours, [n_tiles / 2, n_tiles / 2]),
        ("wall", r.wall_colours, [4, 2]),
    ):
        spec.add_texture(
            name=name,
            type=mujoco.mjtTexture.mjTEXTURE_2D,
            builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
            width=64,
            height=64,
            rgb1=[float(v) for v in colours[0]],
            rgb2=[float(v) for v in colours[1]],
        )
        material = spec.add_material(name=name, texrepeat=repeat, texuniform=False)
        material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = name
    world = spec.worldbody
    light = np.asarray(LIGHT_DIR) / np.linalg.norm(LIGHT_DIR)
    world.add_light(
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
        castshadow=True,
        dir=list(-light),
        ambient=[AMBIENT] * 3,
        diffuse=[DIFFUSE] * 3,
        specular=[SPECULAR] * 3,
    )
    world.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[h, h, 0.1], material="floor")
    for name, pos, size in [
        ("wall_px", (h + t, 0, wh / 2), (t, h + 2 * t, wh / 2)),
        ("wall_nx", (-h - t, 0, wh / 2), (t, h + 2 * t, wh / 2)),
        ("wall_py", (0, h + t, wh / 2), (h + 2 * t, t, wh / 2)),
        ("wall_ny", (0, -h - t, wh / 2), (h + 2 * t, t, wh / 2)),
    ]:
        world.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_BOX, pos=list(pos), size=list(size), material="wall")
    for slot in np.flatnonzero(r.active):
        kind = KINDS[int(r.kind[slot])]
        size = np.zeros(3)
        n = {"box": 3, "ellipsoid": 3, "sphere": 1}.get(kind, 2)
        size[:n] = r.size[slot][:n]
        world.add_geom(
            name=object_geom_name(slot),
            type=_GEOM[kind],
            pos=[float(v) for v in r.centre[slot]],
            quat=list(_quat(float(r.yaw[slot]), kind == "capsule")),
            size=list(size),
            rgba=[*(float(v) for v in r.colour[slot]), 1.0],
        )
    eye = world.add_camera(name="eye", pos=[float(camera_xy[0]), float(camera_xy[1]), EYE_HEIGHT], fovy=FOVY_DEG)
    eye.alt.type = mujoco.mjtOrientation.mjORIENTATION_XYAXES
    eye.alt.xyaxes = [float(v) for v in camera_xyaxes().split()]
    return spec


def room_to_mjcf(room: Room, camera_xy: tuple[float, float] = (0.0, 0.0)) -> str:
    """MJCF text of `room_spec` (MuJoCo's own writing of it): `mujoco.MjModel.from_xml_string` loads it."""
    return room_spec(room, camera_xy).to_xml()
