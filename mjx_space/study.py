"""`python -m mjx_space.study NAME`: run a study of the experiments file (its settings as sweeps), then report it.

    python -m mjx_space.study --list
    python -m mjx_space.study NAME [--config F] [--out DIR] [--only LABEL ...] [--resume] [--report-only] [--dask
    [SCHEDULER]]
    python -m mjx_space.study NAME --check      # every setting's config, plugins and body at its real sizes; writes
    nothing

Each setting is a sweep into OUT/LABEL (default OUT: runs/study_NAME); a finished one is skipped, an unfinished one
continues with --resume. Before the first run the claims are registered in OUT/registration.json. With --dask each
setting is a task of Dask's distributed scheduler (a LocalCluster on 127.0.0.1 without an address), in a worker process
of its own; a worker that dies is replaced and its task resumes from the checkpoints. The report (OUT/report.md,
report.json, study.png) is made from the files alone (`mjx_space.study_report`).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

from mjx_space.config import ConfigError, default_file, make_config, upgrade_recorded
from mjx_space.studies import Study, get_study, load_studies, parse_study, register

EXIT_CONFIG, EXIT_DIVERGED, EXIT_WRITE = 2, 3, 4
WORKER_ENV = {"MJX_SPACE_CPU_DEVICES": "1", "OMP_NUM_THREADS": "1"}
CONNECT_TIMEOUT = 10  # seconds to reach a scheduler


def state(study: Study, folder: Path, label: str) -> str:
    """'finished', 'unfinished' (checkpoints, no results), 'new'; ConfigError if the folder holds another config's
    sweep.
    """
    sub = folder / label
    expected = {"config": study.config(label).to_dict(), "seed": study.settings[label].seed}
    res_path, meta = sub / "results.json", sub / "checkpoints" / "meta.json"
    if res_path.exists():
        res = json.loads(res_path.read_text())
        recorded = make_config(upgrade_recorded(res["config"])).to_dict()
        want = (
            dict(expected["config"], precision=recorded["precision"])
            if expected["config"]["precision"] == "auto"
            else expected["config"]
        )
        if recorded != want or res.get("seed", 0) != expected["seed"]:
            diff = sorted(k for k in want if recorded.get(k) != want[k]) or ["seed"]
            raise ConfigError(
                f"{sub}: holds the results of another config (differs in {', '.join(diff[:4])}): "
                "move it away, or use another --out"
            )
        return "finished"
    return "unfinished" if meta.exists() else "new"


def run_setting(
    file: str, name: str, label: str, folder: str, sharing: int = 1, progress: bool = False, worker: bool = True
) -> dict:
    """Run (or resume) one setting's sweep; returns its label, whether it ran, and its time (the task a Dask worker
    runs:
    worker=True sets up its devices, MJX_SPACE_CPU_DEVICES of them)."""
    from mjx_space import devices
    from mjx_space.loop import run_sweep

    if worker:
        devices.use_cpu_cores()
    study = get_study(name, file)
    sub = Path(folder) / label
    resume = (sub / "checkpoints" / "meta.json").exists() and not (sub / "results.json").exists()
    if (sub / "results.json").exists():
        return {"label": label, "ran": False, "seconds": 0.0}
    t0 = time.perf_counter()
    s = study.settings[label]
    run_sweep(
        study.config(label),
        sub,
        f"{name}/{label}",
        s.seed,
        resume,
        progress=progress,
        sharing=sharing,
        log=lambda line: print(f"{label}: {line}", file=sys.stderr, flush=True),
    )
    from mjx_space.shape import publish_runs

    publish_runs(sub)
    return {
        "label": label,
        "ran": True,
        "resumed": resume,
        "seconds": round(time.perf_counter() - t0, 1),
        "pid": os.getpid(),
    }


def setting_groups(file: str, name: str, label: str) -> int:
    """How many groups of runs a setting's sweep has on a worker (its devices decide the grouping)."""
    from mjx_space import devices
    from mjx_space.run import groups

    devices.use_cpu_cores()
    cfg = get_study(name, file).config(label)
    try:
        return len(groups(cfg.n_runs, devices.group_size(cfg.runs_per_step)))
    except ValueError as e:
        raise ConfigError(str(e)) from None


def run_group(file: str, name: str, label: str, folder: str, group: int, sharing: int = 1) -> dict:
    """Train one group of a setting's runs (a Dask task): its checkpoints and records in the setting's folder, nothing
    else.
    """
    from mjx_space import devices
    from mjx_space.loop import run_sweep

    devices.use_cpu_cores()
    sub = Path(folder) / label
    if (sub / "results.json").exists():
        return {"label": label, "group": group, "ran": False, "seconds": 0.0}
    study = get_study(name, file)
    t0 = time.perf_counter()
    run_sweep(
        study.config(label),
        sub,
        f"{name}/{label}",
        study.settings[label].seed,
        resume=True,
        progress=False,
        sharing=sharing,
        only=(group,),
        log=lambda line: print(f"{label}: {line}", file=sys.stderr, flush=True),
    )
    return {
        "label": label,
        "group": group,
        "ran": True,
        "seconds": round(time.perf_counter() - t0, 1),
        "pid": os.getpid(),
    }


def finish_setting(file: str, name: str, label: str, folder: str, sharing: int, *parts: dict) -> dict:
    """A setting whose groups have all been trained: its results, figures and published runs (a Dask task after its
    groups).
    """
    out = run_setting(file, name, label, folder, sharing, False)
    return out | {
        "ran": out["ran"] or any(p["ran"] for p in parts),
        "seconds": round(sum(p["seconds"] for p in parts) + out["seconds"], 1),
    }


def run_local(study: Study, folder: Path, labels: list[str], progress: bool) -> list[dict]:
    """Each setting in turn in this process (the claims registered first)."""
    register(study, folder, labels)
    out = []
    for i, label in enumerate(labels):
        print(f"[{i + 1}/{len(labels)}] {label}: running into {folder / label}", file=sys.stderr, flush=True)
        out.append(run_setting(str(study.file), study.name, label, str(folder), 1, progress, worker=False))
        print(f"[{i + 1}/{len(labels)}] {label}: done in {out[-1]['seconds']:.0f} s", file=sys.stderr, flush=True)
    return out


def local_cluster(n_workers: int | None = None):
    """A LocalCluster of single-threaded worker processes, one per core, on 127.0.0.1 only, its dashboard off."""
    from distributed import LocalCluster

    n = n_workers or os.cpu_count() or 1
    return LocalCluster(
        n_workers=n,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
        scheduler_port=0,
        env=WORKER_ENV,
        silence_logs=40,
    )


def workers_per_host(client) -> int:
    """The most worker processes the cluster has on one machine (they share its memory)."""
    from collections import Counter

    hosts = Counter(w["host"] for w in client.scheduler_info(n_workers=-1)["workers"].values())
    return max(hosts.values()) if hosts else 1


def run_dask(
    study: Study, folder: Path, labels: list[str], scheduler: str | None, n_workers: int | None = None
) -> list[dict]:
    """Each setting as a task of Dask's distributed scheduler; a task whose worker dies is run again (from the
    checkpoints).
    """
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise ConfigError('--dask needs Dask\'s distributed: pip install "mjx_space[cluster]"') from None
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
            from mjx_space import memory
            from mjx_space.devices import precision_for

            for label in labels:  # refused here, in one line, before any task starts
                cfg = study.config(label)
                memory.check(cfg.replace(precision=precision_for(cfg.precision)), max(cfg.runs_per_step, 1), sharing)
            register(study, folder, labels)
            where = scheduler or f"a local cluster of {sharing} worker processes on 127.0.0.1"
            print(f"{len(labels)} settings on {where}, one task per group of runs", file=sys.stderr, flush=True)
            futures = {}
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
                print(
                    f"[{i + 1}/{len(labels)}] {res['label']}:"
                    f" {'done in ' + str(round(res['seconds'])) + ' s' if res['ran'] else 'finished before'}",
                    file=sys.stderr,
                    flush=True,
                )
            return out
    finally:
        if cluster is not None:
            cluster.close()


def parser() -> argparse.ArgumentParser:
    """The command line."""
    p = argparse.ArgumentParser(
        prog="python -m mjx_space.study",
        description=(
            "Run a registered study (settings as sweeps, claims "
            "tested as one Holm family), or report it from its files."
        ),
    )
    p.add_argument("name", nargs="?", help="the study's name in the experiments file")
    p.add_argument("--list", action="store_true", help="list the studies of the file and exit")
    p.add_argument(
        "--config",
        type=Path,
        default=None,
        help="experiments YAML file (default: ./experiments.yaml if there is one, else the package's)",
    )
    p.add_argument("--out", type=Path, help="the study's folder (default: runs/study_NAME)")
    p.add_argument(
        "--only", nargs="+", metavar="LABEL", help="run these settings only (the report takes every setting's files)"
    )
    p.add_argument("--resume", action="store_true", help="continue the settings that have unfinished checkpoints")
    p.add_argument("--report-only", action="store_true", help="run nothing: write the report from the folder's files")
    p.add_argument(
        "--check",
        action="store_true",
        help="run nothing: check every setting (config, plugins, body, memory) at its real sizes, write nothing",
    )
    p.add_argument(
        "--dask",
        nargs="?",
        const="",
        metavar="SCHEDULER",
        help=(
            "run the settings as Dask tasks: on the scheduler at this address, or on a local cluster (one worker per"
            " core)"
        ),
    )
    p.add_argument(
        "--cpu-devices",
        type=int,
        metavar="N",
        help="local runs: CPU cores exposed as JAX devices (default: every core)",
    )
    p.add_argument(
        "--workers", type=int, metavar="N", help="--dask without a scheduler: worker processes (default: one per core)"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar (local runs)")
    return p


def check(study: Study, folder: Path, labels: list[str]) -> list[str]:
    """Each setting through the sweep's own checks (ConfigError naming the setting); its 'ok' line. Writes nothing."""
    from mjx_space import devices
    from mjx_space.loop import check_sweep

    lines = []
    for label in labels:
        cfg = study.config(label)
        try:
            need = check_sweep(
                cfg.replace(precision=devices.precision_for(cfg.precision)),
                folder / label,
                warn=lambda line: print(f"warning: setting '{label}': {line}", file=sys.stderr),
            )
        except ConfigError as e:
            raise ConfigError(f"setting '{label}': {e}") from None
        lines.append(
            f"ok: {label}: {cfg.n_runs} runs x {len(cfg.modes)} modes, about {need['total'] / 1e9:.1f} GB of memory"
        )
    return lines


def listing(path: Path) -> str:
    """One line a study: its name, settings, runs and claims."""
    lines = []
    for name, raw in load_studies(path).items():
        s = parse_study(name, raw, path)
        runs = sorted({x.runs for x in s.settings.values()})
        lines.append(
            f"{name}: {len(s.settings)} settings x {'/'.join(map(str, runs))} runs, {len(s.claims)} claims, "
            f"{len(s.explore)} explored" + (f" - {s.description.splitlines()[0]}" if s.description else "")
        )
    return "\n".join(lines) or f"{path}: no studies"


def main(argv: list[str] | None = None) -> int:
    """Command line entry point."""
    args = parser().parse_args(argv)
    path = args.config or default_file()
    try:
        if args.list:
            print(listing(path))
            return 0
        if not args.name:
            raise ConfigError("name a study (python -m mjx_space.study --list shows them)")
        study = get_study(args.name, path)
        folder = args.out or Path("runs") / f"study_{study.name}"
        labels = args.only or list(study.settings)
        if unknown := [x for x in labels if x not in study.settings]:
            raise ConfigError(
                f"--only: no setting '{unknown[0]}' in study '{study.name}' (settings: {', '.join(study.settings)})"
            )
        if folder.exists() and not folder.is_dir():
            raise ConfigError(f"--out {folder}: exists and is not a folder")
        if args.check:
            from mjx_space import devices

            devices.use_cpu_cores(args.cpu_devices)
            print("\n".join(check(study, folder, labels)))
            print(f"ok: study {study.name} can run here ({len(labels)} settings); nothing was written")
            return 0
        if args.report_only and not folder.is_dir():
            raise ConfigError(
                f"--report-only: no study folder {folder} (give the folder the study ran into with --out)"
            )
        if not args.report_only:
            states = {label: state(study, folder, label) for label in labels}
            if (stuck := [x for x, s in states.items() if s == "unfinished"]) and not args.resume:
                raise ConfigError(f"{folder / stuck[0]}: an unfinished sweep: add --resume to continue it")
            todo = [x for x in labels if states[x] != "finished"]
            for label in labels:
                if states[label] == "finished":
                    print(f"{label}: finished before, skipped", file=sys.stderr)
            if todo:
                if args.dask is None:
                    from mjx_space import devices

                    if args.cpu_devices is not None and args.cpu_devices < 1:
                        raise ConfigError(f"--cpu-devices: expected N >= 1, got {args.cpu_devices}")
                    devices.use_cpu_cores(args.cpu_devices)
                    run_local(study, folder, todo, not args.no_progress)
                else:
                    if args.workers is not None and (args.workers < 1 or args.dask):
                        raise ConfigError("--workers: an integer >= 1, for a local cluster (--dask without an address)")
                    run_dask(study, folder, todo, args.dask or None, args.workers)
        from mjx_space.study_report import write

        write(study, folder)
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_CONFIG
    except OSError as e:
        from mjx_space.sweep import write_failure

        print(f"error: {write_failure(folder, e)}", file=sys.stderr)
        return EXIT_WRITE
    except Exception as e:
        from mjx_space.loop import Diverged

        if isinstance(e, Diverged):
            print(f"error: {e}; finished runs are kept in their settings' checkpoints", file=sys.stderr)
            return EXIT_DIVERGED
        raise
    print((folder / "report.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
