"""Procedural rooms as pytrees of fixed shape, and their export to MJCF for MuJoCo."""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
from flax import struct

from mjx_space.choices import LOOKS, OBJECTS, SHADINGS
from mjx_space.scene import WALL_TOP

HALF_SIZE = 3.5
WALL_HEIGHT = WALL_TOP
GRID = (-2.49, -0.83, 0.83, 2.49)
JITTER = 0.3
N_OBJECTS = 16

KINDS = ("box", "sphere", "cylinder", "capsule", "ellipsoid")
SLOTS_PER_KIND = 4
N_SLOTS = len(KINDS) * SLOTS_PER_KIND
SLOT_KIND = np.repeat(np.arange(len(KINDS)), SLOTS_PER_KIND)
# Per kind, the MuJoCo geom size (half extents for box, radii for ellipsoid, radius + half length
# for cylinder and capsule) and the height of the centre above the floor. Capsules lie along their
# local x axis; everything else stands on its local z axis. Sizes follow the reference (docs/reference.md: 0.85 m).
KIND_SIZE = np.array(
    [
        [0.425, 0.425, 0.425],
        [0.45, 0.45, 0.45],
        [0.30, 0.425, 0.0],
        [0.22, 0.205, 0.0],
        [0.425, 0.26, 0.34],
    ],
    np.float32,
)
KIND_CENTRE_Z = np.array([0.425, 0.45, 0.425, 0.22, 0.34], np.float32)
N_HUES = 12

# The reference look (docs/reference.md): per room, a floor and a wall colour of uniform hue, saturation
# uniform over these ranges and brightness (the mean of R, G, B) uniform over the reference's textures'
# ranges; world-fixed multiplicative detail on DETAIL_CELL cells, uniform in 1 +- DETAIL_AMPLITUDE
# (floor, walls) at texture_detail 1.
FLOOR_SATURATION, FLOOR_BRIGHTNESS = (0.2, 0.7), (0.09, 0.86)
WALL_SATURATION, WALL_BRIGHTNESS = (0.1, 0.6), (0.30, 0.72)
DETAIL_CELL = 0.02
DETAIL_AMPLITUDE = (0.14, 0.25)
SHADOW_DIRECT = 0.8  # reference shading: the share of direct light a shadowed point keeps


@dataclasses.dataclass(frozen=True)
class Style:
    """How rooms look, one key per part (hashable: a static argument of the jitted programs).

    look: floor and wall colours ("reference": drawn per room over the reference's brightness
    ranges; "plain": the earlier pale floor and dark walls; "checker": jittered checkers).
    texture_detail: amplitude of the world-fixed fine detail, relative to the reference's (0: none).
    shading: "reference" (ambient unshadowed, direct light x 0.8 in shadow, view-independent
    specular) or "phong" (the earlier: no direct light in shadow, Blinn-Phong specular).
    objects: "balanced" (three or four objects of each kind) or "replacement" (each of the 16
    drawn uniformly, as the reference does; the camera then branches on each object's kind).
    """

    look: str = "reference"
    texture_detail: float = 1.0
    shading: str = "reference"
    objects: str = "balanced"

    def __post_init__(self):
        if self.look not in LOOKS:
            raise ValueError(f"look: expected one of {LOOKS}, got {self.look!r}")
        if self.shading not in SHADINGS:
            raise ValueError(f"shading: expected one of {SHADINGS}, got {self.shading!r}")
        if self.objects not in OBJECTS:
            raise ValueError(f"objects: expected one of {OBJECTS}, got {self.objects!r}")
        if not (
            isinstance(self.texture_detail, (int, float)) and 0 <= self.texture_detail <= 1 / max(DETAIL_AMPLITUDE)
        ):
            raise ValueError(
                f"texture_detail: expected a number in [0, {1 / max(DETAIL_AMPLITUDE):g}], got {self.texture_detail!r}"
            )

    @classmethod
    def of(cls, cfg) -> Style:
        """The style of a Config."""
        return cls(look=cfg.look, texture_detail=float(cfg.texture_detail), shading=cfg.shading, objects=cfg.objects)


PLAIN = Style(look="plain", texture_detail=0.0, shading="phong")  # the look before the reference's was measured


def hsv(h: jax.Array, s: float, v: float) -> jax.Array:
    """HSV to RGB in [0, 1] (jnp, vectorised over h)."""
    i = jnp.floor(h * 6.0)
    f = h * 6.0 - i
    p, q, t = v * (1 - s), v * (1 - f * s), v * (1 - (1 - f) * s)
    i = i.astype(jnp.int32) % 6
    r = jnp.choose(i, [v, q, p, p, t, v], mode="clip")
    g = jnp.choose(i, [t, v, v, q, p, p], mode="clip")
    b = jnp.choose(i, [p, p, t, v, v, q], mode="clip")
    return jnp.stack([r, g, b], -1)


@struct.dataclass
class Room:
    """One room: 20 object slots, of which 16 are active, and how floor, walls and light look.

    Balanced objects (`kinds_fixed`): every kind has 4 slots of static kind (`SLOT_KIND`); each
    room fills 3 of each kind plus a 4th of one kind drawn at random, so the five shapes are drawn
    evenly and the camera knows each slot's kind when it compiles. Drawn with replacement: the
    first 16 slots are active and `kind` says what each is. Arrays keep a fixed shape (rooms vmap).
    """

    active: jax.Array  # (20,) bool
    kind: jax.Array  # (20,) int32 index into KINDS
    centre: jax.Array  # (20, 3) world position of each object's centre
    yaw: jax.Array  # (20,) rotation about z
    size: jax.Array  # (20, 3) MuJoCo geom size, see KIND_SIZE
    colour: jax.Array  # (20, 3) RGB in [0, 1]
    floor_colours: jax.Array  # (2, 3) the two tile colours
    floor_tile: jax.Array  # () tile side in metres
    wall_colours: jax.Array  # (2, 3) the two panel colours (checker) or wall and circle colours (reference)
    wall_panel: jax.Array  # () panel width in metres
    tile_gain: jax.Array  # (2, 2) per-tile brightness jitter, floor and walls: gain = a + b * hash(tile)
    wall_circles: jax.Array  # () bool: a circle in each wall panel instead of a checker of panels
    detail: jax.Array  # (2,) amplitude of the world-fixed fine detail on the floor and on the walls
    shadow_direct: jax.Array  # () share of direct light kept in shadow (0: only ambient remains)
    specular_view: jax.Array  # () bool: Blinn-Phong (view-dependent) specular instead of the reference's
    kinds_fixed: bool = struct.field(pytree_node=False, default=True)  # kind == SLOT_KIND (static, for the camera)


def _uniform(key: jax.Array, lo_hi: tuple[float, float]) -> jax.Array:
    return jax.random.uniform(key, (), minval=lo_hi[0], maxval=lo_hi[1])


def _colour(
    key: jax.Array, hue: jax.Array, saturation: tuple[float, float], brightness: tuple[float, float]
) -> jax.Array:
    """An RGB colour of the given hue, a uniform saturation and a uniform brightness (mean of R, G, B; clipped to 1)."""
    k_s, k_b = jax.random.split(key)
    c = hsv(hue, _uniform(k_s, saturation), 1.0)
    return jnp.clip(c * _uniform(k_b, brightness) / jnp.mean(c), 0.0, 1.0)


def sample_room(key: jax.Array, style: Style = Style()) -> Room:
    """Draw one room from a PRNG key: 16 objects on the jittered 4 x 4 grid, floor and walls as `style` says.

    The objects are the same whatever the style (same key, same draws); so are the tile and panel sizes.
    """
    if not isinstance(style, Style):
        raise ValueError(f"style: expected a mjx_space.room.Style, got {style!r}")
    k_extra, k_cells, k_jit, k_yaw, k_hue, k_floor, k_wall, k_tile = jax.random.split(key, 8)
    if style.objects == "balanced":
        extra_kind = jax.random.randint(k_extra, (), 0, len(KINDS))
        in_kind = np.tile(np.arange(SLOTS_PER_KIND), len(KINDS))
        active = (in_kind < SLOTS_PER_KIND - 1) | (jnp.asarray(SLOT_KIND) == extra_kind)
        kind = jnp.asarray(SLOT_KIND, jnp.int32)
    else:
        active = jnp.arange(N_SLOTS) < N_OBJECTS
        kind = jax.random.randint(jax.random.fold_in(k_extra, 1), (N_SLOTS,), 0, len(KINDS))
    order = jnp.cumsum(active) - 1
    cells = jax.random.permutation(k_cells, N_OBJECTS)[jnp.clip(order, 0, N_OBJECTS - 1)]
    grid = jnp.asarray(GRID, jnp.float32)
    xy = jnp.stack([grid[cells // 4], grid[cells % 4]], -1)
    xy = xy + jax.random.uniform(k_jit, (N_SLOTS, 2), minval=-JITTER, maxval=JITTER)
    centre = jnp.concatenate([xy, jnp.asarray(KIND_CENTRE_Z)[kind][:, None]], -1)
    yaw = jax.random.uniform(k_yaw, (N_SLOTS,), minval=-jnp.pi, maxval=jnp.pi)
    hue = jax.random.randint(k_hue, (N_SLOTS,), 0, N_HUES) / N_HUES
    colour = hsv(hue, 0.9, 0.9)
    h_floor, h_wall = jax.random.uniform(k_floor, ()), jax.random.uniform(k_wall, ())
    if style.look == "reference":
        floor = _colour(jax.random.fold_in(k_floor, 1), h_floor, FLOOR_SATURATION, FLOOR_BRIGHTNESS)
        wall = _colour(jax.random.fold_in(k_wall, 1), h_wall, WALL_SATURATION, WALL_BRIGHTNESS)
        floor_colours, wall_colours = jnp.stack([floor, floor]), jnp.stack([wall, wall])
        tile_gain = jnp.array([[1.0, 0.0], [1.0, 0.0]], jnp.float32)
    elif style.look == "checker":
        floor_colours = jnp.stack([hsv(h_floor, 0.45, 0.85), hsv(h_floor, 0.45, 0.62)])
        wall_colours = jnp.stack([hsv(h_wall, 0.2, 0.42), hsv(h_wall, 0.2, 0.26)])
        tile_gain = jnp.array([[0.92, 0.16], [0.9, 0.2]], jnp.float32)
    else:
        floor_colours = jnp.stack([hsv(h_floor, 0.4, 0.86), hsv(h_floor, 0.4, 0.81)])
        wall_colours = jnp.stack([hsv(h_wall, 0.06, 0.32), hsv(h_wall, 0.06, 0.2)])
        tile_gain = jnp.array([[1.0, 0.0], [1.0, 0.0]], jnp.float32)
    tile = jax.random.uniform(k_tile, (2,), minval=jnp.array([0.35, 0.4]), maxval=jnp.array([0.6, 0.9]))
    return Room(
        active=active,
        kind=kind,
        centre=centre,
        yaw=yaw,
        size=jnp.asarray(KIND_SIZE)[kind],
        colour=colour,
        floor_colours=floor_colours,
        floor_tile=tile[0],
        wall_colours=wall_colours,
        wall_panel=tile[1],
        tile_gain=tile_gain,
        wall_circles=jnp.asarray(style.look == "plain"),
        detail=jnp.asarray(DETAIL_AMPLITUDE, jnp.float32) * style.texture_detail,
        shadow_direct=jnp.float32(SHADOW_DIRECT if style.shading == "reference" else 0.0),
        specular_view=jnp.asarray(style.shading == "phong"),
        kinds_fixed=style.objects == "balanced",
    )
