"""A jitted ray-cast camera: analytic ray-primitive intersections, Lambert + ambient shading, hard shadows.

Rays are traced in each object's local frame. The agent's camera is placed by a `SensorPose`: it translates (at
EYE_HEIGHT, or at the pose's heights) and, given yaws, turns about the vertical; without them its ray directions are
constants. A first loop keeps one packed int32 per ray (distance and id of the nearest hit); a second derives normals,
colours and shadow rays from it and packs each pixel's colour into one uint32 (see `_pack` and `shade` for why single
outputs matter to XLA)."""

from __future__ import annotations

import functools
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from mjx_space.checks import check_last_dim, check_positive_int, check_range
from mjx_space.room import DETAIL_CELL, HALF_SIZE, KINDS, N_SLOTS, SLOTS_PER_KIND, WALL_HEIGHT, Room
from mjx_space.scene import (
    AMBIENT,
    DIFFUSE,
    EYE_HEIGHT,
    FOVY_DEG,
    LIGHT_DIR,
    PITCH,
    SHININESS,
    SKY,
    SPECULAR,
    SensorPose,
)  # noqa: F401

FAR = 100.0
EPS = 1e-4
FLOOR_ID = N_SLOTS
WALL_IDS = tuple(range(N_SLOTS + 1, N_SLOTS + 5))  # walls at x = +h, x = -h, y = +h, y = -h
SKY_ID = N_SLOTS + 5
_INF = jnp.inf


class Hit(NamedTuple):
    """What rays hit: distance along the (unit) ray, id, world point, unit normal, object colour."""

    t: jax.Array
    id: jax.Array
    point: tuple
    normal: tuple
    colour: tuple


def pinhole_dirs(forward, up, fovy_deg: float, resolution: int) -> np.ndarray:
    """Unit ray directions (R*R, 3) through pixel centres; row 0 at the top, column 0 at the left."""
    f = np.asarray(forward, np.float64)
    f /= np.linalg.norm(f)
    right = np.cross(f, np.asarray(up, np.float64))
    right /= np.linalg.norm(right)
    true_up = np.cross(right, f)
    half = np.tan(np.deg2rad(fovy_deg) / 2)
    c = ((np.arange(resolution) + 0.5) / resolution * 2 - 1) * half
    u, v = np.meshgrid(c, -c)  # v: +half at the top row
    d = f + u[..., None] * right + v[..., None] * true_up
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    return d.reshape(-1, 3).astype(np.float32)


@functools.cache
def agent_dirs(resolution: int) -> np.ndarray:
    """Ray directions of the agent's camera: yaw 0 (looking along +x), pitched down by PITCH."""
    forward = (np.cos(PITCH), 0.0, -np.sin(PITCH))
    return pinhole_dirs(forward, (0.0, 0.0, 1.0), FOVY_DEG, resolution)


# ---- ray-primitive intersections in the primitive's local frame; o, d are (x, y, z) tuples ----


def _first_root(a, b, c):
    """Smallest positive root of a t^2 + 2 b t + c (inf if none ahead)."""
    disc = b * b - a * c
    sq = jnp.sqrt(jnp.maximum(disc, 0.0))
    t0 = (-b - sq) / a
    t1 = (-b + sq) / a
    t = jnp.where(t0 > EPS, t0, t1)
    return jnp.where((disc >= 0) & (t > EPS), t, _INF)


def _t_ellipsoid(o, d, size):
    """Ellipsoid (and sphere) with radii size."""
    rx, ry, rz = size[0], size[1], size[2]
    ox, oy, oz = o[0] / rx, o[1] / ry, o[2] / rz
    dx, dy, dz = d[0] / rx, d[1] / ry, d[2] / rz
    return _first_root(dx * dx + dy * dy + dz * dz, ox * dx + oy * dy + oz * dz, ox * ox + oy * oy + oz * oz - 1)


def _slab(o, d, h):
    inv = 1.0 / jnp.where(jnp.abs(d) < 1e-12, 1e-12, d)
    t1, t2 = (-h - o) * inv, (h - o) * inv
    return jnp.minimum(t1, t2), jnp.maximum(t1, t2)


def _t_box(o, d, size):
    """Box with half extents size."""
    n0, f0 = _slab(o[0], d[0], size[0])
    n1, f1 = _slab(o[1], d[1], size[1])
    n2, f2 = _slab(o[2], d[2], size[2])
    tn = jnp.maximum(jnp.maximum(n0, n1), n2)
    tf = jnp.minimum(jnp.minimum(f0, f1), f2)
    t = jnp.where(tn > EPS, tn, tf)
    return jnp.where((tn <= tf) & (t > EPS), t, _INF)


def _t_cylinder(o, d, size):
    """Cylinder about local z, radius size[0], half height size[1], with its two caps."""
    r, hh = size[0], size[1]
    t = _first_root(d[0] * d[0] + d[1] * d[1], o[0] * d[0] + o[1] * d[1], o[0] * o[0] + o[1] * o[1] - r * r)
    t = jnp.where(jnp.abs(o[2] + t * d[2]) <= hh, t, _INF)
    for zc in (hh, -hh):
        tc = (zc - o[2]) / jnp.where(jnp.abs(d[2]) < 1e-12, 1e-12, d[2])
        x, y = o[0] + tc * d[0], o[1] + tc * d[1]
        t = jnp.where((tc > EPS) & (x * x + y * y <= r * r) & (tc < t), tc, t)
    return t


def _t_capsule(o, d, size):
    """Capsule about local x, radius size[0], half length of its segment size[1]."""
    r, hl = size[0], size[1]
    t = _first_root(d[1] * d[1] + d[2] * d[2], o[1] * d[1] + o[2] * d[2], o[1] * o[1] + o[2] * o[2] - r * r)
    t = jnp.where(jnp.abs(o[0] + t * d[0]) <= hl, t, _INF)
    a = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
    for xc in (hl, -hl):
        ox = o[0] - xc
        ts = _first_root(a, ox * d[0] + o[1] * d[1] + o[2] * d[2], ox * ox + o[1] * o[1] + o[2] * o[2] - r * r)
        t = jnp.minimum(t, ts)
    return t


_T_KIND = {
    "box": _t_box,
    "sphere": _t_ellipsoid,
    "cylinder": _t_cylinder,
    "capsule": _t_capsule,
    "ellipsoid": _t_ellipsoid,
}


def _n_kind(kind: str, q, size):
    """Outward (unnormalised) local normal of a primitive at local surface point q."""
    x, y, z = q
    if kind in ("sphere", "ellipsoid"):
        return x / size[0] ** 2, y / size[1] ** 2, z / size[2] ** 2
    if kind == "box":
        ax, ay, az = jnp.abs(x) / size[0], jnp.abs(y) / size[1], jnp.abs(z) / size[2]
        on_x = (ax >= ay) & (ax >= az)
        on_y = ~on_x & (ay >= az)
        on_z = ~on_x & ~on_y
        return jnp.where(on_x, jnp.sign(x), 0.0), jnp.where(on_y, jnp.sign(y), 0.0), jnp.where(on_z, jnp.sign(z), 0.0)
    if kind == "cylinder":
        cap = jnp.abs(z) >= size[1] - 1e-3
        return jnp.where(cap, 0.0, x), jnp.where(cap, 0.0, y), jnp.where(cap, jnp.sign(z), 0.0)
    cx = jnp.clip(x, -size[1], size[1])
    return x - cx, y, z


def _local(v, c, s, centre=None):
    """Rotate world vectors into a frame turned by yaw (cos c, sin s) about z, after shifting."""
    x, y, z = v
    if centre is not None:
        x, y, z = x - centre[0], y - centre[1], z - centre[2]
    return c * x + s * y, -s * x + c * y, z


def _over_slots(room: Room, o, d, init, update):
    """Fold update(acc, t, slot, active) over every object slot's ray distances t.

    Balanced rooms: a fori_loop over rounds of one slot per kind, a fifth of the program of a
    fully unrolled loop (XLA compiles in seconds, not tens of seconds) at the cost of one
    materialised carry. Objects drawn with replacement: a loop over the slots that branches on
    each slot's kind (one kind's intersection per slot, as fast as a balanced room when the room
    is not batched; under vmap over rooms every branch is computed, five times the work).
    """
    c_all, s_all = jnp.cos(room.yaw), jnp.sin(room.yaw)
    if not room.kinds_fixed:
        branches = [lambda o_, d_, size, f=_T_KIND[kind]: f(o_, d_, size) for kind in KINDS]

        def one_slot(i, acc):
            c, s = c_all[i], s_all[i]
            size = tuple(room.size[i, k] for k in range(3))
            t = jax.lax.switch(room.kind[i], branches, _local(o, c, s, tuple(room.centre[i])), _local(d, c, s), size)
            return update(acc, t, i, room.active[i])

        return jax.lax.fori_loop(0, N_SLOTS, one_slot, init)

    def one_round(r, acc):
        for k, kind in enumerate(KINDS):
            i = k * SLOTS_PER_KIND + r
            c, s = c_all[i], s_all[i]
            t = _T_KIND[kind](_local(o, c, s, tuple(room.centre[i])), _local(d, c, s), tuple(room.size[i]))
            acc = update(acc, t, i, room.active[i])
        return acc

    return jax.lax.fori_loop(0, SLOTS_PER_KIND, one_round, init)


def _ray_shape(o, d) -> tuple:
    return jnp.broadcast_shapes(*(jnp.shape(v) for v in tuple(o) + tuple(d)))


def _any_object(room: Room, o, d):
    """True where the rays o + t d (t > 0) meet any object."""
    init = jnp.zeros(_ray_shape(o, d), bool)
    return _over_slots(room, o, d, init, lambda acc, t, i, active: acc | (active & (t < _INF)))


_ID_BITS = 5
_ID_MASK = (1 << _ID_BITS) - 1
_MISS = np.int32(np.iinfo(np.int32).max)


def _pack(t, hit_id):
    """One int32 per ray that orders like t: t's bits with the id in the 5 low mantissa bits.

    A running minimum over a single array keeps XLA from recomputing the whole chain of
    intersections for every extra output (distance, id, normal, colour); t loses 5 of 23 bits
    (a relative error below 4e-6). Misses (t = inf) all pack to _MISS.
    """
    packed = (jax.lax.bitcast_convert_type(t, jnp.int32) & ~_ID_MASK) | hit_id
    return jnp.where(t < _INF, packed, _MISS)


def _unpack(key):
    """(t, id) of packed keys; a miss is (FAR, SKY_ID)."""
    miss = key == _MISS
    t = jax.lax.bitcast_convert_type(key & ~_ID_MASK, jnp.float32)
    return jnp.where(miss, FAR, t), jnp.where(miss, SKY_ID, key & _ID_MASK)


def _nearest_key(room: Room, o, d):
    """Packed (distance, id) of the nearest hit among objects, floor and walls (_MISS if none)."""
    init = jnp.full(_ray_shape(o, d), _MISS)
    key = _over_slots(
        room, o, d, init, lambda key, t, i, active: jnp.minimum(key, jnp.where(active, _pack(t, i), _MISS))
    )
    key = jnp.minimum(key, _pack(_floor_t(o, d), FLOOR_ID))
    for w, tw in zip(WALL_IDS, _walls_t(o, d)):
        key = jnp.minimum(key, _pack(tw, w))
    return key


def _object_normal(room: Room, slot, point):
    """Unit outward world normal of object `slot` (per ray) at world points on its surface."""
    c, s = jnp.cos(room.yaw)[slot], jnp.sin(room.yaw)[slot]
    size = tuple(room.size[slot, i] for i in range(3))
    q = _local(point, c, s, tuple(room.centre[slot, i] for i in range(3)))
    kind = room.kind[slot]
    n = [jnp.zeros_like(point[0])] * 3
    for k, name in enumerate(KINDS):
        nk = _n_kind(name, q, size)
        n = [jnp.where(kind == k, nk[i], n[i]) for i in range(3)]
    nx, ny, nz = c * n[0] - s * n[1], s * n[0] + c * n[1], n[2]
    inv = jax.lax.rsqrt(jnp.maximum(nx * nx + ny * ny + nz * nz, 1e-20))
    return nx * inv, ny * inv, nz * inv


def _walls_t(o, d):
    """Distances (4 arrays) to the inner faces of the four walls (one-sided), inf where missed."""
    ts = []
    for axis, sign in ((0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0)):
        da = d[axis]
        toward = sign * da > 1e-12
        t = (sign * HALF_SIZE - o[axis]) / jnp.where(toward, da, 1.0)
        other = o[1 - axis] + t * d[1 - axis]
        z = o[2] + t * d[2]
        ok = toward & (t > EPS) & (jnp.abs(other) <= HALF_SIZE) & (z >= 0) & (z <= WALL_HEIGHT)
        ts.append(jnp.where(ok, t, _INF))
    return ts


def _floor_t(o, d):
    t = -o[2] / jnp.where(d[2] < -1e-12, d[2], -1.0)
    x, y = o[0] + t * d[0], o[1] + t * d[1]
    ok = (d[2] < -1e-12) & (t > EPS) & (jnp.abs(x) <= HALF_SIZE) & (jnp.abs(y) <= HALF_SIZE)
    return jnp.where(ok, t, _INF)


def hit_from_key(room: Room, o, d, key) -> Hit:
    """The full hit (point, normal, colour) of rays whose nearest hit is the packed `key`."""
    t, hit_id = _unpack(key)
    point = tuple(o[i] + t * d[i] for i in range(3))
    slot = jnp.minimum(hit_id, N_SLOTS - 1)
    n_obj = _object_normal(room, slot, point)
    normal = []
    for axis in range(3):
        n = jnp.where(hit_id < N_SLOTS, n_obj[axis], 1.0 if axis == 2 else 0.0)
        for w, wn in zip(WALL_IDS, ((-1.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.0, 1.0, 0.0))):
            n = jnp.where(hit_id == w, wn[axis], n)
        normal.append(n)
    colour = tuple(room.colour[slot, i] for i in range(3))
    return Hit(t, hit_id, point, tuple(normal), colour)


def _hash01(i, j):
    """A cheap deterministic pseudo-random value in [0, 1) per integer cell (i, j)."""
    h = i.astype(jnp.int32) * 73856093 ^ j.astype(jnp.int32) * 19349663
    h = (h ^ (h >> 13)) * 1274126177
    return (h & 1023).astype(jnp.float32) / 1024.0


def _detail(room: Room, hit: Hit) -> jax.Array:
    """The world-fixed fine detail: a gain uniform in 1 +- amplitude per DETAIL_CELL cell of floor or wall.

    Point-sampled at the ray's hit, so a pixel sees one cell's value, which changes as the eye moves
    by a few centimetres (the reference's texel lookups do the same with its texture images).
    """
    x, y, z = hit.point
    on_floor = hit.id == FLOOR_ID
    on_x_wall = (hit.id == WALL_IDS[0]) | (hit.id == WALL_IDS[1])
    u = jnp.floor(jnp.where(on_floor, x, jnp.where(on_x_wall, y, x)) / DETAIL_CELL)
    v = jnp.floor(jnp.where(on_floor, y, z) / DETAIL_CELL) + 1000.0 * (hit.id - FLOOR_ID)
    amplitude = jnp.where(on_floor, room.detail[0], room.detail[1])
    return 1.0 + amplitude * (2.0 * _hash01(u, v) - 1.0)


def _albedo(room: Room, hit: Hit) -> tuple:
    """Surface colour as (r, g, b) arrays: object colours, tiled floor, panelled walls (with their fine detail), sky."""
    x, y, z = hit.point
    fi, fj = jnp.floor(x / room.floor_tile), jnp.floor(y / room.floor_tile)
    odd = jnp.mod(fi + fj, 2.0) > 0.5
    floor_gain = room.tile_gain[0, 0] + room.tile_gain[0, 1] * _hash01(fi, fj)
    on_x_wall = (hit.id == WALL_IDS[0]) | (hit.id == WALL_IDS[1])
    along = jnp.where(on_x_wall, y, x)
    rows = 3 / WALL_HEIGHT
    wi, wj = jnp.floor(along / room.wall_panel), jnp.floor(z * rows)
    du = (along / room.wall_panel - wi - 0.5) * room.wall_panel
    dv = (z * rows - wj - 0.5) / rows
    radius = 0.3 * jnp.minimum(room.wall_panel, 1 / rows)
    panel = jnp.where(room.wall_circles, du * du + dv * dv < radius * radius, jnp.mod(wi + wj, 2.0) > 0.5)
    wall_gain = room.tile_gain[1, 0] + room.tile_gain[1, 1] * _hash01(wi + 31.0, wj)
    detail = _detail(room, hit)
    out = []
    for k in range(3):
        floor = jnp.where(odd, room.floor_colours[1, k], room.floor_colours[0, k]) * floor_gain
        wall = jnp.where(panel, room.wall_colours[1, k], room.wall_colours[0, k]) * wall_gain
        env = jnp.where(hit.id == FLOOR_ID, floor, jnp.where(hit.id == SKY_ID, SKY[k], wall)) * detail
        out.append(jnp.where(hit.id < N_SLOTS, hit.colour[k], env))
    return tuple(out)


def _lit(room: Room, hit: Hit, light) -> jax.Array:
    """1 where the light reaches the hit point (a shadow ray towards it meets nothing), else 0."""
    o = tuple(hit.point[i] + 1e-3 * hit.normal[i] for i in range(3))
    d = tuple(jnp.float32(v) for v in light)
    blocked = _any_object(room, o, d)
    for tw in _walls_t(o, d):
        blocked = blocked | (tw < _INF)
    return jnp.where(blocked, 0.0, 1.0)


def shade(room: Room, hit: Hit, ray_d, shadows: bool = True) -> jax.Array:
    """Packed RGB (one uint32 per ray, see `unpack_rgb`): albedo x (ambient + direct light), the room's shading.

    Reference shading (docs/reference.md): albedo x (AMBIENT + v (DIFFUSE n.l + SPECULAR max(r_z, 0)^2)),
    v = shadow_direct + (1 - shadow_direct) lit, r the light's reflection: ambient is never shadowed
    and the specular does not depend on the view. Phong: albedo x (AMBIENT + DIFFUSE n.l lit) +
    SPECULAR lit (n.h)^SHININESS. One scalar output per ray on purpose: XLA evaluates a fused
    expression once per output element, so an (..., 3) result would trace every pixel three times.
    """
    light = np.asarray(LIGHT_DIR, np.float32) / np.linalg.norm(LIGHT_DIR)
    n = hit.normal
    n_l = n[0] * light[0] + n[1] * light[1] + n[2] * light[2]
    ndotl = jnp.maximum(n_l, 0.0)
    lit = _lit(room, hit, light) if shadows else 1.0
    lit = lit * (ndotl > 0)
    hx, hy, hz = light[0] - ray_d[0], light[1] - ray_d[1], light[2] - ray_d[2]
    hinv = jax.lax.rsqrt(hx * hx + hy * hy + hz * hz)
    ndoth = jnp.maximum((n[0] * hx + n[1] * hy + n[2] * hz) * hinv, 0.0)
    r_z = jnp.maximum(2.0 * n_l * n[2] - light[2], 0.0)
    visible = room.shadow_direct + (1.0 - room.shadow_direct) * lit
    phong = room.specular_view
    gain = AMBIENT + visible * (DIFFUSE * ndotl + jnp.where(phong, 0.0, SPECULAR * r_z * r_z))
    spec = jnp.where(phong, SPECULAR * lit * ndoth**SHININESS, 0.0)
    is_sky = hit.id == SKY_ID
    packed = jnp.uint32(0)
    for k, a in enumerate(_albedo(room, hit)):
        c = jnp.where(is_sky, SKY[k], jnp.clip(a * gain + spec, 0.0, 1.0))
        packed = packed | (jnp.round(c * 255.0).astype(jnp.uint32) << (8 * k))
    return packed


def unpack_rgb(packed: jax.Array) -> jax.Array:
    """uint32 per pixel (r | g << 8 | b << 16) to uint8 RGB (..., 3)."""
    return jax.lax.bitcast_convert_type(packed, jnp.uint8)[..., :3]


def _check_pose(room: Room, pose: SensorPose, resolution) -> int:
    resolution = check_positive_int("resolution", resolution)
    check_last_dim("eye_xy", pose.xy, 2, "eye positions (x, y)")
    lim = HALF_SIZE - 1e-3
    check_range("eye_xy", pose.xy, -lim, lim)
    batch = jnp.shape(pose.xy)[:-1]
    for name in ("z", "yaw"):
        v = getattr(pose, name)
        if v is not None and jnp.shape(v) != batch:
            raise ValueError(f"{name}: expected one value per eye, shape {batch}, got {jnp.shape(v)}")
    if pose.z is not None:
        check_range("z", pose.z, 1e-3, WALL_HEIGHT - 1e-3)
    if pose.yaw is not None:
        check_range("yaw", pose.yaw, -1e3, 1e3)
    if room.active.ndim != 1:
        raise ValueError(
            f"room: expected one room (vmap over rooms for a batch), got active of shape {room.active.shape}"
        )
    return resolution


def _agent_view(room: Room, pose: SensorPose, resolution: int, fn, chunk: int = 64):
    """Apply fn(hit, ray_d) to the agent's view from every eye of a flat pose (xy (n, 2), z and yaw (n,) or None), in
    chunks.

    Two loops: the first keeps only the packed nearest hit per ray, so the intersections are
    materialised once before the second derives normals, colours and shadows from them. Without
    heights the eyes are at EYE_HEIGHT (a constant XLA folds); with yaws each eye turns its rays.
    """
    n = pose.xy.shape[0]
    columns = [pose.xy] + [v[:, None] for v in (pose.z, pose.yaw) if v is not None]
    eyes = jnp.concatenate([jnp.asarray(c, jnp.float32) for c in columns], axis=-1)
    width = eyes.shape[-1]
    size = min(chunk, max(n, 1))
    pad = (-n) % size
    eyes = jnp.concatenate([eyes, jnp.zeros((pad, width), eyes.dtype)]) if pad else eyes
    eyes = eyes.reshape(-1, size, width)
    dirs = jnp.asarray(agent_dirs(resolution))
    fixed = (dirs[None, :, 0], dirs[None, :, 1], dirs[None, :, 2])
    has_z, has_yaw = pose.z is not None, pose.yaw is not None

    def rays(e):
        z = e[:, 2:3] if has_z else jnp.full((e.shape[0], 1), EYE_HEIGHT, jnp.float32)
        o = e[:, 0:1], e[:, 1:2], z
        if not has_yaw:
            return o, fixed
        c, s = jnp.cos(e[:, -1:]), jnp.sin(e[:, -1:])
        dx, dy, dz = fixed
        return o, (c * dx - s * dy, s * dx + c * dy, jnp.broadcast_to(dz, (e.shape[0], dz.shape[1])))

    keys = jax.lax.map(lambda e: _nearest_key(room, *rays(e)), eyes)
    out = jax.lax.map(lambda a: fn(hit_from_key(room, *rays(a[0]), a[1]), rays(a[0])[1]), (eyes, keys))
    out = out.reshape((-1,) + out.shape[2:])[:n]
    return out.reshape((n, resolution, resolution) + out.shape[2:])


@functools.cache
def _bound(kernel, resolution: int, static: tuple):
    return functools.partial(kernel, resolution=resolution, **dict(static))


def as_pose(eye, yaw=None) -> SensorPose:
    """A SensorPose of eyes given as one (an unchanged SensorPose) or as world (x, y) (..., 2) at EYE_HEIGHT, with
    optional yaws."""
    if isinstance(eye, SensorPose):
        if yaw is not None:
            raise ValueError("yaw: give it in the SensorPose, not beside it")
        return eye
    return SensorPose(eye, None, yaw)


def _agent_call(kernel, room: Room, eye, resolution: int, yaw=None, **static):
    """Check the pose, flatten its eyes, run the jitted kernel, restore the batch shape."""
    pose = as_pose(eye, yaw)
    pose = SensorPose(*(None if v is None else jnp.asarray(v, jnp.float32) for v in pose))
    resolution = _check_pose(room, pose, resolution)
    batch = pose.xy.shape[:-1]
    flat = SensorPose(pose.xy.reshape(-1, 2), *(None if v is None else v.reshape(-1) for v in pose[1:]))
    run = _bound(kernel, resolution, tuple(sorted(static.items())))
    out = run(room, flat)
    return out.reshape(batch + out.shape[1:])


def render(room: Room, eye, resolution: int = 16, shadows: bool = True, yaw=None) -> jax.Array:
    """What the agent sees from eyes (a SensorPose, or world (x, y) (..., 2) at EYE_HEIGHT): uint8 RGB (..., R, R, 3).

    yaw (...,), radians, beside (x, y) eyes: the camera turned from +x towards +y (default: every camera
    looks along +x). One device; `devices.over_batch(render, (1,))(room, eyes)` splits the eyes over every core.
    """
    return _agent_call(_render_kernel, room, eye, resolution, yaw, shadows=shadows)


@functools.partial(jax.jit, static_argnames=("resolution", "shadows"))
def _render_kernel(room, pose, resolution, shadows=True):
    return unpack_rgb(_agent_view(room, pose, resolution, lambda hit, d: shade(room, hit, d, shadows)))


def render_depth(room: Room, eye, resolution: int = 16, yaw=None) -> jax.Array:
    """Metres along each of the agent's rays (..., R, R), FAR where nothing is hit (eyes as `render`)."""
    return _agent_call(_depth_kernel, room, eye, resolution, yaw)


@functools.partial(jax.jit, static_argnames=("resolution",))
def _depth_kernel(room, pose, resolution):
    return _agent_view(room, pose, resolution, lambda hit, d: hit.t)


def render_ids(room: Room, eye, resolution: int = 16, yaw=None) -> jax.Array:
    """What each of the agent's rays hits (..., R, R): object slot, FLOOR_ID, WALL_IDS or SKY_ID (eyes as `render`)."""
    return _agent_call(_ids_kernel, room, eye, resolution, yaw)


@functools.partial(jax.jit, static_argnames=("resolution",))
def _ids_kernel(room, pose, resolution):
    return _agent_view(room, pose, resolution, lambda hit, d: hit.id)


@functools.partial(jax.jit, static_argnames=("resolution", "fovy_deg", "shadows"))
def render_view(room: Room, eye, look_at, resolution: int = 256, fovy_deg: float = 60.0, shadows: bool = True):
    """A free camera at `eye` looking at `look_at` (world, 3-vectors): uint8 RGB (R, R, 3)."""
    eye = jnp.asarray(eye, jnp.float32)
    fwd = jnp.asarray(look_at, jnp.float32) - eye
    fwd = fwd / jnp.linalg.norm(fwd)
    right = jnp.cross(fwd, jnp.array([0.0, 0.0, 1.0]))
    right = right / jnp.linalg.norm(right)
    up = jnp.cross(right, fwd)
    half = np.tan(np.deg2rad(fovy_deg) / 2)
    cgrid = jnp.asarray(((np.arange(resolution) + 0.5) / resolution * 2 - 1) * half, jnp.float32)
    u, v = jnp.meshgrid(cgrid, -cgrid)
    dirs = fwd + u[..., None] * right + v[..., None] * up
    dirs = dirs / jnp.linalg.norm(dirs, axis=-1, keepdims=True)
    rows = dirs.reshape(resolution, resolution, 3)

    def rays(row):
        d = (row[:, 0], row[:, 1], row[:, 2])
        return tuple(jnp.full_like(d[0], eye[i]) for i in range(3)), d

    keys = jax.lax.map(lambda row: _nearest_key(room, *rays(row)), rows)
    packed = jax.lax.map(
        lambda a: shade(room, hit_from_key(room, *rays(a[0]), a[1]), rays(a[0])[1], shadows), (rows, keys)
    )
    return unpack_rgb(packed)
