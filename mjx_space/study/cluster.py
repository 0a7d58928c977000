"""A study's settings as tasks of Dask's distributed scheduler: one task per group of runs, then one that writes the
setting's results; a task whose worker dies runs again from the checkpoints. Needs `distributed` (the cluster extra)."""

from __future__ import annotations

import os
import sys
import time
from collections import Counter
from pathlib import Path

from distributed import Client, LocalCluster, as_completed

from mjx_space import memory
from mjx_space.config import ConfigError
from mjx_space.devices import precision_for
from mjx_space.study.local import finish_setting, run_group, setting_groups
from mjx_space.study.registration import register
from mjx_space.study.spec import Study

WORKER_ENV = {"MJX_SPACE_CPU_DEVICES": "1", "OMP_NUM_THREADS": "1"}
CONNECT_TIMEOUT = 10  # seconds to reach a scheduler


def local_cluster(n_workers: int | None = None):
    """A LocalCluster of single-threaded worker processes, one per core, on 127.0.0.1 only and over TLS with Dask's
    temporary credentials (another user of the machine cannot connect to it and run code as the study's owner); the
    scheduler's HTTP server (its dashboard, /health, /metrics: read-only) on a free port of 127.0.0.1."""
    n = n_workers or os.cpu_count() or 1
    return LocalCluster(
        n_workers=n,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address="127.0.0.1:0",
        security=True,
        scheduler_port=0,
        env=WORKER_ENV,
        silence_logs=40,
    )


def workers_per_host(client) -> int:
    """The most worker processes the cluster has on one machine (they share its memory)."""
    hosts = Counter(w["host"] for w in client.scheduler_info(n_workers=-1)["workers"].values())
    return max(hosts.values()) if hosts else 1


def run_dask(
    study: Study, folder: Path, labels: list[str], scheduler: str | LocalCluster | None, n_workers: int | None = None
) -> list[dict]:
    """Each setting as a task of Dask's distributed scheduler (at an address, on a cluster object of this process, or
    on a local cluster started here); a task whose worker dies is run again (from the checkpoints)."""
    cluster = None if scheduler else local_cluster(n_workers)
    try:
        try:
            client = Client(scheduler or cluster, timeout=CONNECT_TIMEOUT)
        except (OSError, TimeoutError) as e:
            raise ConfigError(
                f"--dask {scheduler}: cannot reach the scheduler in {CONNECT_TIMEOUT} s "
                f"({type(e).__name__}): is it running, and is the address tcp://HOST:PORT?"
            ) from None
        with client:
            sharing = workers_per_host(client)
            for label in labels:  # refused here, in one line, before any task starts
                cfg = study.config(label)
                memory.check(cfg.replace(precision=precision_for(cfg.precision)), max(cfg.runs_per_step, 1), sharing)
            register(study, folder, labels)
            where = scheduler or f"a local cluster of {sharing} worker processes on 127.0.0.1"
            print(f"{len(labels)} settings on {where}, one task per group of runs", file=sys.stderr, flush=True)
            futures, t0 = {}, time.perf_counter()
            for label in labels:  # one task per group of runs, then one that writes the setting's results
                n = client.submit(setting_groups, str(study.file), study.name, label, pure=False).result()
                parts = [
                    client.submit(
                        run_group,
                        str(study.file),
                        study.name,
                        label,
                        str(folder),
                        g,
                        sharing,
                        key=f"{study.name}-{label}-group{g}",
                        pure=False,
                        retries=2,
                    )
                    for g in range(n)
                ]
                futures[
                    client.submit(
                        finish_setting,
                        str(study.file),
                        study.name,
                        label,
                        str(folder),
                        sharing,
                        *parts,
                        key=f"{study.name}-{label}",
                        pure=False,
                        retries=2,
                    )
                ] = label
            out = []
            for i, fut in enumerate(as_completed(futures)):
                res = fut.result()
                out.append(res)
                done = (
                    f"done, {time.perf_counter() - t0:.0f} s of wall time since the tasks were submitted, "
                    f"{res['seconds']:.0f} s of its tasks' time summed over the workers"
                )
                print(
                    f"[{i + 1}/{len(labels)}] {res['label']}: {done if res['ran'] else 'finished before'}",
                    file=sys.stderr,
                    flush=True,
                )
            return out
    finally:
        if cluster is not None:
            cluster.close()
