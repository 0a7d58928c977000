"""The built-in worlds, registered by name: the room (our ray-cast camera) and the ether (a smooth random field).

A world is a `types.World(sample, sense, channels, batched)` (its fields are documented there), registered with
`plugins.register("world", NAME)` and picked by a config's `world`.
"""

from __future__ import annotations

import functools

from mjx_space.camera import render
from mjx_space.ether import sample_ether, sense
from mjx_space.plugins import get, register
from mjx_space.room import sample_room
from mjx_space.types import World


def _rooms(key, spec):
    """Procedural rooms in the run's look, seen by our ray-cast camera (`room.sample_room`, `camera.render`)."""
    return sample_room(key, style=spec.style)


def _ether(key, spec):
    """A smooth random sensory field per room, read at the eye's (x, y): no pictures (`ether`)."""
    return sample_ether(key, dim_s=3 * spec.resolution**2)


ROOM = register("world", "room")(
    World(
        sample=_rooms,
        sense=lambda room, pose, resolution: render(room, pose, resolution=resolution),
        # the camera branches on each object's kind: one room at a time
        batched=lambda spec: spec.style.objects != "replacement",
    )
)
ETHER = register("world", "ether")(
    World(sample=_ether, sense=lambda ether, pose, resolution: sense(ether, pose, resolution=resolution))
)


@functools.cache
def world(name: str) -> World:
    """The world registered as name."""
    return get("world", name)
