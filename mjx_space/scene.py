"""Scene constants shared by the body, the camera and the MJCF export: the camera's pose, the light, the sensor pose's
type."""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

EYE_HEIGHT = 1.6  # metres above the floor
PITCH = 0.62  # radians below the horizontal
FOVY_DEG = 70.0  # vertical field of view
LIGHT_DIR = (-0.5, -0.4, 1.0)  # towards the light
AMBIENT, DIFFUSE, SPECULAR, SHININESS = 0.6, 0.35, 0.05, 32
SKY = (0.78, 0.84, 0.92)


def camera_xyaxes() -> str:
    """MJCF `xyaxes` of the agent's camera at yaw 0: image x along -y, image y up and forward (pitched down)."""
    return f"0 -1 0 {np.sin(PITCH):.9f} 0 {np.cos(PITCH):.9f}"


OBJECT_TOP = 0.9  # metres: the tallest object's top (a sphere of radius 0.45 on the floor)
WALL_TOP = 2.0  # metres: the walls' top (room.WALL_HEIGHT); a body's sensor stays between OBJECT_TOP and WALL_TOP


class SensorPose(NamedTuple):
    """Where the sensor is, as the body produces it and the camera reads it (a pytree; each field batched alike).

    xy: world (x, y) (..., 2); z: world height (...,), or None for the planar arm's EYE_HEIGHT; yaw: the
    camera's heading from +x towards +y (...,), or None for the world-fixed orientation (yaw 0).
    """

    xy: Any
    z: Any = None
    yaw: Any = None
