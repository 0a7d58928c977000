"""mjx_space: emergence of spatial coordinates via exploration (Laflaquiere, 2020) in JAX + MuJoCo MJX."""

from mjx_space import devices  # noqa: F401  (first: exposes the CPU cores before JAX starts)

from mjx_space.body import sensor_position
from mjx_space.camera import render, render_depth, render_ids, render_view
from mjx_space.metric import dissimilarity, dissimilarity_reference_variant
from mjx_space.room import Room, room_to_mjcf, sample_room

__all__ = [
    "Room",
    "dissimilarity",
    "dissimilarity_reference_variant",
    "render",
    "render_depth",
    "render_ids",
    "render_view",
    "room_to_mjcf",
    "sample_room",
    "sensor_position",
]
