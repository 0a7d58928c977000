"""The world extension point: a sampled environment (a pytree) and what a sensor senses in it from a SensorPose.

A world is a `World(sample, sense, channels, batched)`, registered by name (`plugins.register("world", NAME)`):
  sample(key, spec) -> env        one room's environment, pure in key (spec: the run's `explore.Exploration`);
  sense(env, pose, resolution) -> uint8 (*L, R, R, channels)   for a SensorPose of leading dims L (a run asks for (2,
  n));
  channels: the values per pixel (dim_s = channels * R^2, the network's sensation);
  batched(spec): whether rooms may be vmapped (False: they are made one after the other, with lax.map).
The room (our ray-cast camera) and the ether (a smooth random field, no pictures) are the two built in.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any, NamedTuple

from mjx_space.camera import render
from mjx_space.ether import sample_ether, sense
from mjx_space.plugins import SampleFn, SenseFn, register
from mjx_space.room import sample_room


class World(NamedTuple):
    """A world: how to sample one room's environment and what a sensor senses in it (see the module's docstring)."""

    sample: SampleFn
    sense: SenseFn
    channels: int = 3
    batched: Callable[[Any], bool] = lambda spec: True

    def dim_s(self, resolution: int) -> int:
        """A sensation's values: channels x resolution^2."""
        return self.channels * resolution**2


ROOM = register("world", "room")(
    World(
        sample=lambda key, spec: sample_room(key, style=spec.style),
        sense=lambda room, pose, resolution: render(room, pose, resolution=resolution),
        batched=lambda spec: (
            spec.style.objects != "replacement"
        ),  # the camera branches on each object's kind: one room at a time
    )
)
ETHER = register("world", "ether")(
    World(
        sample=lambda key, spec: sample_ether(key, dim_s=3 * spec.resolution**2),
        sense=lambda ether, pose, resolution: sense(ether, pose, resolution=resolution),
    )
)


@functools.cache
def world(name: str) -> World:
    """The world registered as name."""
    from mjx_space.plugins import get

    return get("world", name)
