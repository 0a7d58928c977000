"""Test settings: MuJoCo renders offscreen through EGL (software Mesa on CPU machines)."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
