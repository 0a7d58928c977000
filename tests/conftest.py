"""Test settings: MuJoCo renders offscreen through EGL (software Mesa on CPU machines); the cores are
exposed as JAX devices as the entry points do, with the same compilation cache (the user's, one folder
per CPU: MJX_SPACE_COMPILATION_CACHE=off runs the suite without it), so that the sweep's subprocesses
and a second run of the suite do not compile the same programs again."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

from mjx_space.devices import use_cpu_cores  # noqa: E402

use_cpu_cores()
