"""Test settings: MuJoCo renders offscreen through EGL (software Mesa on CPU machines); the cores are
exposed as JAX devices as the entry points do, with the same compilation cache (the user's, one folder
per CPU: MJX_SPACE_COMPILATION_CACHE=off runs the suite without it), so that the sweep's subprocesses
and a second run of the suite do not compile the same programs again. The suite keeps every program
there, not only those that took JAX's default second to compile: the tests run under `disable_jit`
compile hundreds of one-operation programs each, which then load in a fraction of the time."""

import os

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
os.environ.setdefault("JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS", "0")  # read by jax at import, and by subprocesses

from mjx_space.devices import use_cpu_cores  # noqa: E402

use_cpu_cores()


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """The tests marked slow first (in their files' order), so that `-n 2` never starts a two-minute sweep last."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)
