"""Scene constants shared by the body, the camera and the MJCF export: the camera's pose and the light."""

from __future__ import annotations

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
