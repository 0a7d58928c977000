"""`devices.over_batch` splits a batch over the devices and gives the plain call's numbers; the world's functions place
nothing; `use_cpu_cores` writes its XLA flags."""

import ast
import os
import warnings
from pathlib import Path

import jax
import numpy as np
import pytest

import mjx_space as ms
from mjx_space import devices

PACKAGE = Path(ms.__file__).parent


@pytest.mark.slow
@pytest.mark.parametrize("n", [1, 7, 64])
def test_over_batch_renders_the_plain_calls_pixels(n):
    """Any batch size (padded to the device count, the padding dropped): the same uint8 images, the same shape."""
    room = ms.sample_room(jax.random.key(3))
    eyes = np.random.default_rng(n).uniform(-3, 3, (n, 2)).astype(np.float32)
    split = devices.over_batch(ms.render, (1,))(room, eyes, resolution=8)
    np.testing.assert_array_equal(split, ms.render(room, eyes, resolution=8))


@pytest.mark.slow
def test_over_batch_kinematics_and_broadcast_arguments():
    """Two batch arguments split alike: MJX's positions to float32 rounding of a different batch layout."""
    rng = np.random.default_rng(0)
    m = rng.uniform(-1, 1, (33, 4)).astype(np.float32)
    base = rng.uniform(-1, 1, (33, 2)).astype(np.float32)
    np.testing.assert_allclose(
        devices.over_batch(ms.sensor_position, (0, 1))(m, base), ms.sensor_position(m, base), atol=1e-6
    )


def test_world_functions_choose_no_devices():
    """body, camera, room, ether, motors and model import nothing from devices: they compute, callers place."""
    for name in ("body", "camera", "room", "ether", "motors", "model", "explore"):
        tree = ast.parse((PACKAGE / f"{name}.py").read_text())
        imported = {
            a.name
            for node in ast.walk(tree)
            if isinstance(node, ast.ImportFrom) and node.module == "mjx_space.devices"
            for a in node.names
        }
        imported |= {
            a.name
            for node in ast.walk(tree)
            if isinstance(node, ast.ImportFrom) and node.module == "mjx_space"
            for a in node.names
            if a.name == "devices"
        }
        assert not imported, f"mjx_space/{name}.py imports {imported} from devices"


@pytest.mark.parametrize(
    "avx512, user_flags, n, want",
    [
        (True, "", 1, "--xla_cpu_prefer_vector_width=512"),
        (True, "", 2, "--xla_cpu_prefer_vector_width=512 --xla_cpu_multi_thread_eigen=false"),
        (
            True,
            "--xla_cpu_prefer_vector_width=256",
            2,
            "--xla_cpu_prefer_vector_width=256 --xla_cpu_multi_thread_eigen=false",
        ),
        (False, "", 1, ""),
        (False, "", 2, "--xla_cpu_multi_thread_eigen=false"),
    ],
)
def test_use_cpu_cores_writes_its_flags_and_keeps_the_users(monkeypatch, avx512, user_flags, n, want):
    """512-bit vectors on AVX-512 CPUs unless the user chose a width; one Eigen thread per device only with several."""
    jax.devices()  # started: use_cpu_cores can no longer change this process's device count, only write the flags
    monkeypatch.setenv("XLA_FLAGS", user_flags)
    monkeypatch.setattr(devices, "has_avx512", lambda: avx512)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        devices.use_cpu_cores(n)
    assert os.environ.get("XLA_FLAGS", "") == want


def test_cpu_info_reads_the_model_and_the_flags_that_matter():
    """The model and flags are /proc/cpuinfo's (if any), the flags a subset of CPU_FLAGS; the key is stable."""
    info = devices.cpu_info()
    assert set(info["flags"]) <= set(devices.CPU_FLAGS)
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.exists():
        text = cpuinfo.read_text()
        assert info["model"] in text
        flags = next(line for line in text.splitlines() if line.startswith(("flags", "Features"))).split(":")[1].split()
        assert info["flags"] == [f for f in devices.CPU_FLAGS if f in flags]
    assert info["key"] == devices.cpu_info()["key"]


@pytest.mark.parametrize("setting", ["", "off", "0", "/some/where"])
def test_compilation_cache_folder_is_per_cpu_and_can_be_turned_off(monkeypatch, tmp_path, setting):
    """One folder per CPU and jaxlib under the user's cache (or the folder given); off turns it off."""
    import jaxlib

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setenv(devices.CACHE_ENV, setting)
    folder = devices.compilation_cache_dir()
    if setting in ("off", "0"):
        assert folder is None
        return
    root = Path(setting) if setting else tmp_path / "mjx_space"
    assert folder == root / f"jax-{jaxlib.__version__}-{devices.cpu_info()['key']}"
    monkeypatch.setattr(devices, "cpu_info", lambda: {"model": "other", "flags": [], "key": "x86_64-000000000000"})
    assert devices.compilation_cache_dir() != folder


@pytest.mark.slow
def test_a_second_process_reads_its_programs_from_the_cache(tmp_path):
    """A program compiled by one process is written to the cache and read back by the next (a hit, no new entry)."""
    import subprocess
    import sys

    code = (
        "from mjx_space import devices; devices.use_cpu_cores(1); import jax, jax.numpy as jnp; "
        "jax.config.update('jax_persistent_cache_min_compile_time_secs', 0); hits = []; "
        "jax.monitoring.register_event_listener(lambda e, **kw: hits.append(e) if e.endswith('cache_hits') else None); "
        "print(float(jax.jit(lambda x: jnp.sin(x) @ x.T)(jnp.ones((64, 64))).sum()), len(hits))"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("XLA_FLAGS", "JAX_COMPILATION_CACHE_DIR")}
    env[devices.CACHE_ENV] = str(tmp_path)
    run = lambda: subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    entries = lambda: sorted(p.name for p in tmp_path.rglob("*-cache"))
    first = run()
    assert first.returncode == 0, first.stderr
    written = entries()
    assert any("jit__lambda" in name for name in written)
    second = run()
    assert second.returncode == 0, second.stderr
    (value, hits_first), (again, hits_second) = (r.stdout.split() for r in (first, second))
    assert again == value and int(hits_first) == 0
    if "Loading XLA:CPU AOT result" in second.stderr:
        pytest.skip("XLA:CPU refuses this CPU's own cached programs (jax-ml/jax#38445): the cache only costs disk here")
    assert int(hits_second) >= 1 and entries() == written


@pytest.mark.parametrize(
    "flags, backend, want",
    [
        (["avx2", "fma", "avx512f", "avx512_bf16", "amx_tile", "amx_bf16"], "cpu", "bfloat16"),
        (["avx2", "fma"], "cpu", "float32"),
        (["avx2", "fma", "avx512f", "avx512_bf16"], "cpu", "float32"),
        (["avx2", "fma"], "gpu", "bfloat16"),
    ],
)
def test_auto_precision_is_bfloat16_only_where_products_are_native(monkeypatch, flags, backend, want):
    """auto: bfloat16 with AMX or on a GPU, float32 on CPUs that emulate it; a named precision is kept."""
    monkeypatch.setattr(devices, "cpu_info", lambda: {"model": "x", "flags": flags, "key": "k"})
    monkeypatch.setattr(devices.jax, "default_backend", lambda: backend)
    assert devices.precision_for("auto") == want
    assert devices.precision_for("float32") == "float32" and devices.precision_for("bfloat16") == "bfloat16"
