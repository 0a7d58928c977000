"""Devices: the one module that chooses them, lays runs out over them and brings results back.

XLA:CPU runs one jitted loop on one core; `use_cpu_cores()` exposes the cores as separate devices
(JAX's public `jax_num_cpu_devices` setting), so that work sharded over `jax.devices()` uses every
core (and every GPU on a GPU host). Entry points call it before any JAX computation; importing the
package changes nothing. `--cpu-devices N` (sweep, bench) or MJX_SPACE_CPU_DEVICES=N chooses N (1: one device).
The device count is JAX's own setting; the two XLA flags written have no JAX setting: one Eigen
thread per device when there are several, and, on CPUs with AVX-512 only, 512-bit vectors in
XLA:CPU's element-wise loops (about 4% faster steps on an AVX-512 Xeon; no measure moved over 20
paired runs, docs/performance.md). It also turns on JAX's persistent compilation cache in a folder
per CPU (`use_compilation_cache`), so that a second process does not compile the same programs again.
"""

from __future__ import annotations

import functools
import hashlib
import os
import platform
import warnings
from pathlib import Path
from typing import Any

import jax
import jax.numpy as jnp
import jaxlib
import numpy as np
from jax.experimental import multihost_utils
from jax.sharding import Mesh, NamedSharding, PartitionSpec

_ONE_THREAD = "--xla_cpu_multi_thread_eigen=false"
_VECTOR_WIDTH = "--xla_cpu_prefer_vector_width=512"
CPU_FLAGS = ("avx2", "fma", "avx512f", "avx512_bf16", "amx_tile", "amx_bf16")  # those that decide XLA:CPU's speed here
CACHE_ENV = "MJX_SPACE_COMPILATION_CACHE"


@functools.lru_cache(maxsize=1)
def cpu_info() -> dict:
    """This machine's CPU: its model name, which of CPU_FLAGS it has, and a short key of all its flags (for caches).

    Read from /proc/cpuinfo on Linux; elsewhere the model is platform.processor() and no flag is known.
    """
    fields: dict[str, str] = {}
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, _, value = line.partition(":")
            fields.setdefault(key.strip(), value.strip())
    except OSError:
        pass
    model = fields.get("model name") or fields.get("Model") or platform.processor() or platform.machine()
    flags = set((fields.get("flags") or fields.get("Features") or "").split())
    digest = hashlib.sha256(" ".join([platform.machine(), model, *sorted(flags)]).encode()).hexdigest()[:12]
    return {"model": model, "flags": [f for f in CPU_FLAGS if f in flags], "key": f"{platform.machine()}-{digest}"}


def has_avx512() -> bool:
    """Whether this CPU has AVX-512 (where XLA:CPU's 512-bit vectors are measured to help)."""
    return "avx512f" in cpu_info()["flags"]


def precision_for(precision: str) -> str:
    """The products' precision a Config's `precision` means here: "auto" is the faster one as measured, else itself.

    bfloat16 where the products are native: CPUs with AMX (an AMX Xeon trains about 1.9x faster in it)
    and GPUs (unmeasured there); float32 on other CPUs, which emulate bfloat16 (an AVX2 EPYC trains about 1.2x faster in
    float32 at the paper's sizes). docs/performance.md has the measurements.
    """
    if precision != "auto":
        return precision
    return "bfloat16" if bf16_native() else "float32"


def bf16_native() -> bool:
    """Whether bfloat16 products are native here (a GPU, or a CPU with AMX), not emulated."""
    return jax.default_backend() != "cpu" or "amx_bf16" in cpu_info()["flags"]


def compilation_cache_dir() -> Path | None:
    """Where compiled programs are kept: one folder per CPU and jaxlib, under MJX_SPACE_COMPILATION_CACHE or the user's
    cache.

    MJX_SPACE_COMPILATION_CACHE=off (or 0, false, no) turns the cache off (None); another value is the folder
    to use instead of ~/.cache/mjx_space (XDG_CACHE_HOME is respected). A CPU of other flags or another jaxlib
    gets a folder of its own, so a program compiled for one CPU is never served to another.
    """
    chosen = os.environ.get(CACHE_ENV, "").strip()
    if chosen.lower() in ("off", "0", "false", "no"):
        return None

    root = (
        Path(chosen).expanduser()
        if chosen
        else (Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "mjx_space")
    )
    return root / f"jax-{jaxlib.__version__}-{cpu_info()['key']}"


def use_compilation_cache() -> Path | None:
    """Turn JAX's persistent compilation cache on in `compilation_cache_dir()`; returns the folder, or None if off.

    A folder the user gave JAX itself (JAX_COMPILATION_CACHE_DIR, jax_compilation_cache_dir) is kept.
    A folder that cannot be created leaves the cache off with a warning: compiling again is only slower.
    """
    if jax.config.jax_compilation_cache_dir:
        return Path(jax.config.jax_compilation_cache_dir)
    folder = compilation_cache_dir()
    if folder is None:
        return None
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        warnings.warn(f"compilation cache off: cannot create {folder} ({e.strerror or type(e).__name__})", stacklevel=2)
        return None
    jax.config.update("jax_compilation_cache_dir", str(folder))
    return folder


def use_cpu_cores(n: int | None = None) -> int:
    """Expose n CPU cores (default: MJX_SPACE_CPU_DEVICES, else all) as JAX devices; returns the device count.

    Must run before JAX's first computation; later, it warns and leaves the devices as they are. On a CPU with AVX-512,
    XLA:CPU prefers 512-bit vectors unless XLA_FLAGS chooses a width (on an AVX2 EPYC the flag gave the same smoke
    numbers bit for bit, so nothing is written there). With several devices each gets one thread: intra-op threads of
    two devices sharing a pool were seen to deadlock (in the metric), and spinning BLAS threads only slow each other
    down. The compilation cache is turned on (`use_compilation_cache`)."""
    use_compilation_cache()
    flags = os.environ.get("XLA_FLAGS", "")
    if n is None and "--xla_force_host_platform_device_count" in flags:
        return jax.device_count()  # the user chose with XLA's own flag
    if n is None:
        n = int(os.environ.get("MJX_SPACE_CPU_DEVICES", os.cpu_count() or 1))
    if n < 1:
        raise ValueError(f"use_cpu_cores: expected n >= 1, got {n}")
    written = [] if "--xla_cpu_prefer_vector_width" in flags or not has_avx512() else [_VECTOR_WIDTH]
    if n > 1 and _ONE_THREAD not in flags:
        written.append(_ONE_THREAD)
    if written:
        os.environ["XLA_FLAGS"] = " ".join([flags, *written]).strip()
    try:
        jax.config.update("jax_num_cpu_devices", n)
    except RuntimeError:
        if jax.default_backend() == "cpu" and jax.local_device_count() != n:
            warnings.warn(
                f"use_cpu_cores({n}): JAX has started already with {jax.local_device_count()} "
                "device(s); call it before any JAX computation",
                stacklevel=2,
            )
    return jax.device_count()


def initialize_distributed(
    coordinator: str | None = None, num_processes: int | None = None, process_id: int | None = None
) -> bool:
    """Join a multi-process (multi-host) run through `jax.distributed`; True if one was joined.

    Each argument falls back on JAX_COORDINATOR_ADDRESS, JAX_NUM_PROCESSES, JAX_PROCESS_ID. With
    coordinator "auto", JAX detects the cluster itself (Slurm, Open MPI, Cloud TPU). With none of
    them, this is a single-process run and nothing happens. Call it before any JAX computation.
    """
    coordinator = coordinator or os.environ.get("JAX_COORDINATOR_ADDRESS")
    num_processes = num_processes if num_processes is not None else _int_env("JAX_NUM_PROCESSES")
    process_id = process_id if process_id is not None else _int_env("JAX_PROCESS_ID")
    if coordinator is None and num_processes is None and process_id is None:
        return False
    if coordinator == "auto":
        jax.distributed.initialize()
        return True
    if coordinator is None or num_processes is None or process_id is None:
        raise ValueError(
            "a multi-process run needs all of --coordinator HOST:PORT, --num-processes N and "
            "--process-id I (or JAX_COORDINATOR_ADDRESS, JAX_NUM_PROCESSES, JAX_PROCESS_ID)"
        )
    if not 0 <= process_id < num_processes:
        raise ValueError(f"--process-id: expected 0 <= I < {num_processes}, got {process_id}")
    jax.distributed.initialize(coordinator, num_processes, process_id)
    return True


def _int_env(name: str) -> int | None:
    value = os.environ.get(name)
    if value is None:
        return None
    try:
        return int(value)
    except ValueError:
        raise ValueError(f"{name}: expected an integer, got {value!r}") from None


def jit_disabled() -> bool:
    """Whether JAX runs op by op (`jax.disable_jit()`): then nothing is sharded, every call is plain."""
    return bool(jax.config.jax_disable_jit)


def is_main() -> bool:
    """Whether this process writes files and draws progress (the first of a multi-process run)."""
    return jax.process_index() == 0


def mesh() -> Mesh:
    """A one-axis mesh ("d") over every device of every process."""
    return Mesh(jax.devices(), ("d",))


def local_mesh() -> Mesh:
    """A one-axis mesh ("d") over this process's devices, for work on arrays held by this process."""
    return Mesh(jax.local_devices(), ("d",))


def group_size(runs_per_step: int) -> int:
    """Runs trained together: runs_per_step, or one per device (0); it must divide over the devices."""
    n_dev = jax.device_count()
    group = runs_per_step or n_dev
    if group % n_dev:
        raise ValueError(
            f"runs_per_step: {group} runs do not divide over {n_dev} devices; use a multiple of "
            f"{n_dev}, 0 (one per device), or MJX_SPACE_CPU_DEVICES to set the device count"
        )
    return group


def over_runs(fn):
    """fn jit-compiled with its arguments' and results' leading (runs) axis split over every device."""
    spec = PartitionSpec("d")
    return jax.jit(jax.shard_map(fn, mesh=mesh(), in_specs=spec, out_specs=spec, check_vma=False))


def put_runs(host: np.ndarray) -> jax.Array:
    """A host array laid out along its leading (runs) axis over the devices of every process."""
    sharding = NamedSharding(mesh(), PartitionSpec("d"))
    return jax.make_array_from_callback(host.shape, sharding, lambda index: host[index])


def to_host(tree: Any) -> Any:
    """Numpy copies of arrays that may span several processes, the same on every process."""

    def one(x):
        if isinstance(x, jax.Array) and not x.is_fully_addressable:
            return multihost_utils.process_allgather(x, tiled=True)
        return np.asarray(x)

    return jax.tree.map(one, tree)


def on_first_device(tree: Any) -> Any:
    """The tree gathered to host and put on this process's first device (work that must not be split)."""
    return jax.device_put(to_host(tree), jax.local_devices()[0])


def sync(name: str) -> None:
    """Wait for every process (no-op in a single-process run)."""
    if jax.process_count() > 1:
        multihost_utils.sync_global_devices(name)


@functools.lru_cache(maxsize=64)
def _sharded(fn, n_args: int, batch_argnums: tuple[int, ...], static: tuple):
    specs = tuple(PartitionSpec("d") if i in batch_argnums else PartitionSpec() for i in range(n_args))
    bound = functools.partial(fn, **dict(static)) if static else fn
    return jax.jit(
        jax.shard_map(bound, mesh=local_mesh(), in_specs=specs, out_specs=PartitionSpec("d"), check_vma=False)
    )


def over_batch(fn, batch_argnums: tuple[int, ...] = (0,)):
    """fn with the leading axis of its batch arguments split over this process's devices: every core at once.

    `devices.over_batch(ms.render, (1,))(room, eyes)` renders the eyes (N, 2), or a SensorPose of N eyes, half on each
    of two cores (a batch argument may be a pytree of arrays sharing their leading axis). The other positional arguments
    are replicated; keyword arguments are static (hashable). The batch is padded to a multiple of the device count and
    the padding dropped again; with one device, a batch smaller than the device count, or jit disabled, it is a plain
    call. The compiled programs are cached per (fn, arguments' layout, keywords), the 64 most recent; fn should be a
    module-level function so that its program is reused."""

    def split(*args, **kwargs):
        n_dev = jax.local_device_count()
        n = np.shape(jax.tree.leaves(args[batch_argnums[0]])[0])[0]
        if n_dev == 1 or n < n_dev or jit_disabled():
            return fn(*args, **kwargs)
        pad = (-n) % n_dev
        grow = lambda a: jnp.concatenate([jnp.asarray(a), jnp.repeat(jnp.asarray(a)[-1:], pad, 0)])
        padded = [jax.tree.map(grow, a) if i in batch_argnums and pad else a for i, a in enumerate(args)]
        out = _sharded(fn, len(args), tuple(batch_argnums), tuple(sorted(kwargs.items())))(*padded)
        return jax.tree.map(lambda x: x[:n], out)

    return split
