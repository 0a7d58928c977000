"""mjx_space: emergence of spatial coordinates via exploration (Laflaquiere, 2020) in JAX + MuJoCo MJX.

The public API is loaded on first use, so that `import mjx_space.config` needs no JAX and importing
the package sets nothing up but one guard (`_unshadow_warp`): entry points choose the devices
(`mjx_space.devices.use_cpu_cores`).
Every function computes on one device; to use every core, call `devices.use_cpu_cores()` before
anything else and split a batch with `over_batch`, e.g. `ms.over_batch(ms.render, (1,))(room, eyes)`.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from typing import Any


def _unshadow_warp() -> None:
    """A folder named `warp` on the import path (the `warp` study's output in the working folder, which `python -m` puts
    first) is a namespace package that MuJoCo's optional `import warp` takes for NVIDIA Warp and then fails on with an
    AttributeError; such a folder is marked absent, and MuJoCo goes on without Warp as where none is installed."""
    if "warp" not in sys.modules and (spec := importlib.util.find_spec("warp")) is not None and spec.origin is None:
        sys.modules["warp"] = None


_unshadow_warp()

_API = {
    "Body": "body",
    "MjcfBody": "body",
    "SensorPose": "scene",
    "body_xml": "body",
    "check_body": "body",
    "sensor": "body",
    "Room": "room",
    "Style": "room",
    "image_statistics": "imagestats",
    "dissimilarity": "metric",
    "dissimilarity_reference_variant": "metric",
    "dissimilarity_split": "metric",
    "over_batch": "devices",
    "render": "camera",
    "render_depth": "camera",
    "render_ids": "camera",
    "render_view": "camera",
    "room_to_mjcf": "room_mjcf",
    "sample_room": "room",
    "sample_ether": "ether",
    "sense": "ether",
    "sensor_pose": "body",
    "sensor_position": "body",
    "load_config": "experiments",
    "make_config": "config",
    "make_train": "train",
    "run_key": "run",
    "run_sweep": "loop",
}

__all__ = sorted(_API)


def __getattr__(name: str) -> Any:
    if name in _API:
        return getattr(importlib.import_module(f"mjx_space.{_API[name]}"), name)
    raise AttributeError(f"module 'mjx_space' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_API))
