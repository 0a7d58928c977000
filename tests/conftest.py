"""Test settings: MuJoCo renders offscreen through EGL (software Mesa on CPU machines); the cores are
exposed as JAX devices as the entry points do; compiled programs are cached on disk so that the
sweep's subprocesses don't compile the same thing twice."""

import os
import tempfile
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
os.environ.setdefault("JAX_COMPILATION_CACHE_DIR", str(Path(tempfile.gettempdir()) / "mjx_space_test_jax_cache"))

from mjx_space.devices import use_cpu_cores  # noqa: E402

use_cpu_cores()
