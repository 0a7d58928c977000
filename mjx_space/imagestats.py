"""How a world's pictures change with the sensor's position: the image statistics we compare with the reference's.

Per room, eyes uniform in the inner square (yaw 0, the camera's usual height and pitch), images
scaled to [-1, 1] as the network sees them, brightness the mean of R, G and B; each measure is
summarised as [median, min, max] over rooms (docs/reference.md has the reference's values):
  var                  variance of each of the 768 values across the room's positions, mean over values
  lum_mean             mean brightness of the room's images
  lum_std_within_room  std over positions of an image's mean brightness
  pix_std_img          std of the pixels' brightness inside one image, mean over images
  dxD, dyD             mean over values and positions of (s(p + D e) - s(p))^2, a move of D metres along +x / +y
                       (pairs whose moved eye leaves the square [-MOVE_LIMIT, MOVE_LIMIT]^2 dropped)
  ratio_x1.0_0.05      dx1.0 / dx0.05, large-scale over fine-scale change: the median is the ratio of the two
                       medians (as the reference's figure), min and max are over the rooms' own ratios
"""

from __future__ import annotations

import functools
import json
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

from mjx_space.camera import render
from mjx_space.checks import check_positive_int
from mjx_space.ether import sample_ether, sense
from mjx_space.room import Style, sample_room

EYE_LIMIT = 2.4
MOVE_LIMIT = 2.45
MOVES = (0.05, 0.1, 0.2, 0.5, 1.0)
MEASURES = (
    "var",
    "lum_mean",
    "lum_std_within_room",
    "pix_std_img",
    *(f"d{a}{d}" for d in MOVES for a in "xy"),
    "ratio_x1.0_0.05",
)


# The reference simulator's rooms measured the same way (10 rooms, its code unchanged; reference.json,
# docs/reference.md):
# [median, min, max] over rooms.
_REF = json.loads((Path(__file__).with_name("reference.json")).read_text())["image_stats"]["summary"]
REFERENCE = {k: tuple(v) for k, v in _REF.items()} | {
    "ratio_x1.0_0.05": (_REF["dx1.0"][0] / _REF["dx0.05"][0], None, None)
}


def _scaled(images: jax.Array) -> jax.Array:
    return images.astype(jnp.float32) / 127.5 - 1.0


def room_statistics(images: jax.Array, moved: jax.Array, eyes: np.ndarray) -> dict[str, float]:
    """The measures of one room from its images (n, R, R, 3) at eyes (n, 2) and moved[axis, k] at eyes + MOVES[k]
    e_axis."""
    s = np.asarray(_scaled(images))
    lum = s.mean(-1)
    out = {
        "var": float(s.reshape(len(s), -1).var(0).mean()),
        "lum_mean": float(lum.mean()),
        "lum_std_within_room": float(lum.mean((1, 2)).std()),
        "pix_std_img": float(lum.reshape(len(s), -1).std(1).mean()),
    }
    for a, axis in (("x", 0), ("y", 1)):
        for k, d in enumerate(MOVES):
            keep = eyes[:, axis] + d <= MOVE_LIMIT
            diff = np.asarray(_scaled(moved[axis, k]))[keep] - s[keep]
            out[f"d{a}{d}"] = float(np.mean(diff**2))
    out["ratio_x1.0_0.05"] = out["dx1.0"] / out["dx0.05"]
    return out


@functools.partial(jax.jit, static_argnames=("n_positions", "style", "world", "resolution"))
def _views(key: jax.Array, n_positions: int, style: Style, world: str, resolution: int):
    """One room's eyes, images and moved images, pure in key."""
    k_room, k_eye = jax.random.split(key)
    eyes = jax.random.uniform(k_eye, (n_positions, 2), minval=-EYE_LIMIT, maxval=EYE_LIMIT)
    offsets = jnp.asarray(MOVES, jnp.float32)
    moved = jnp.stack([eyes[None] + offsets[:, None, None] * jnp.eye(2)[axis] for axis in range(2)])
    moved = jnp.minimum(moved, MOVE_LIMIT)  # dropped afterwards; keeps the camera's input in range
    if world == "ether":
        field = sample_ether(k_room, 3 * resolution**2)
        look = lambda e: sense(field, e, resolution=resolution)
    else:
        room = sample_room(k_room, style)
        look = lambda e: render(room, e, resolution=resolution)
    return eyes, look(eyes), look(moved)


def image_statistics(
    style: Style = Style(),
    n_rooms: int = 10,
    n_positions: int = 300,
    seed: int = 0,
    world: str = "room",
    resolution: int = 16,
) -> dict:
    """The measures of n_rooms rooms (module docstring): {"rooms": [per-room dicts], "summary": {measure: [median, min,
    max]}}."""
    check_positive_int("n_rooms", n_rooms)
    check_positive_int("n_positions", n_positions)
    if world not in ("room", "ether"):
        raise ValueError(f"world: expected room or ether, got {world!r}")
    rooms = []
    for key in jax.random.split(jax.random.PRNGKey(seed), n_rooms):
        eyes, images, moved = _views(key, n_positions, style, world, resolution)
        rooms.append(room_statistics(images, moved, np.asarray(eyes)))
    summary = {
        m: [float(np.median(v)), float(np.min(v)), float(np.max(v))] for m in MEASURES for v in [[r[m] for r in rooms]]
    }
    summary["ratio_x1.0_0.05"][0] = summary["dx1.0"][0] / summary["dx0.05"][0]
    return {
        "style": {"look": style.look, "texture_detail": style.texture_detail, "shading": style.shading},
        "world": world,
        "n_rooms": n_rooms,
        "n_positions": n_positions,
        "seed": seed,
        "rooms": rooms,
        "summary": summary,
    }


def _cell(v) -> str:
    return f"{v[0]:.3g}" + (f" [{v[1]:.3g}, {v[2]:.3g}]" if v[1] is not None else "")


def format_statistics(results: list[tuple[str, dict]], reference: bool = True) -> str:
    """Side-by-side table (markdown) of the summaries of several worlds, median [min, max], and the reference's."""
    names = [name for name, _ in results] + (["reference simulator"] if reference else [])
    lines = ["| measure | " + " | ".join(names) + " |", "|---" * (len(names) + 1) + "|"]
    for m in MEASURES:
        cells = [_cell(r["summary"][m]) for _, r in results] + ([_cell(REFERENCE[m])] if reference else [])
        lines.append(f"| {m} | " + " | ".join(cells) + " |")
    return "\n".join(lines)
