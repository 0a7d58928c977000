"""Devices: expose the CPU cores to XLA as separate devices, and shard batches over all of them.

XLA:CPU runs one jitted loop on one core; with `--xla_force_host_platform_device_count` set to
the core count, work sharded over `jax.devices()` uses every core (and every GPU on a GPU host).
This module must be imported before JAX initialises its backends: `mjx_space/__init__.py` does it
first. Set MJX_SPACE_CPU_DEVICES=N to choose N (1 turns it off).
"""

from __future__ import annotations

import functools
import os
import sys

_FLAG = "--xla_force_host_platform_device_count"


def _expose_cpu_cores() -> None:
    flags = os.environ.get("XLA_FLAGS", "")
    if _FLAG in flags or "jax" in sys.modules and _backends_ready():
        return
    n = int(os.environ.get("MJX_SPACE_CPU_DEVICES", os.cpu_count() or 1))
    if n > 1:
        # One thread per device: intra-op threads of two devices sharing one pool can deadlock
        # (seen in the metric), and spinning BLAS threads only slow each other down.
        os.environ["XLA_FLAGS"] = f"{flags} {_FLAG}={n} --xla_cpu_multi_thread_eigen=false".strip()


def _backends_ready() -> bool:
    try:
        from jax._src import xla_bridge

        return bool(xla_bridge._backends)
    except Exception:
        return True


_expose_cpu_cores()

import jax  # noqa: E402
import jax.numpy as jnp  # noqa: E402
from jax.sharding import Mesh, PartitionSpec  # noqa: E402


def initialize_distributed(coordinator: str | None = None, num_processes: int | None = None,
                           process_id: int | None = None) -> bool:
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
        raise ValueError("a multi-process run needs all of --coordinator HOST:PORT, --num-processes N and "
                         "--process-id I (or JAX_COORDINATOR_ADDRESS, JAX_NUM_PROCESSES, JAX_PROCESS_ID)")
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


def mesh() -> Mesh:
    """A one-axis mesh ("d") over every device of every process."""
    return Mesh(jax.devices(), ("d",))


def local_mesh() -> Mesh:
    """A one-axis mesh ("d") over this process's devices, for work on arrays held by this process."""
    return Mesh(jax.local_devices(), ("d",))


@functools.cache
def _sharded(fn, n_args: int, batch_argnums: tuple[int, ...]):
    specs = tuple(PartitionSpec("d") if i in batch_argnums else PartitionSpec() for i in range(n_args))
    return jax.jit(jax.shard_map(fn, mesh=local_mesh(), in_specs=specs, out_specs=PartitionSpec("d"), check_vma=False))


def shard_batch(fn, *args, batch_argnums: tuple[int, ...] = (1,)):
    """Run fn(*args) with the leading axis of the batch arguments split over this process's devices.

    fn must be hashable and stable (a module-level function or a cached partial) so that its
    compiled program is reused. The batch is padded to a multiple of the device count and the
    padding dropped again; the other arguments are replicated. With one device: a plain call.
    """
    n_dev = jax.local_device_count()
    n = args[batch_argnums[0]].shape[0]
    if n_dev == 1 or n < n_dev:
        return fn(*args)
    pad = (-n) % n_dev
    padded = [
        jnp.concatenate([a, jnp.repeat(a[-1:], pad, 0)]) if i in batch_argnums and pad else a
        for i, a in enumerate(args)
    ]
    out = _sharded(fn, len(args), batch_argnums)(*padded)
    return jax.tree.map(lambda x: x[:n], out)
