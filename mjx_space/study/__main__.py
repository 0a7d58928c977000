"""`python -m mjx_space.study NAME`: run a study of the experiments file (its settings as sweeps), then report it.

    python -m mjx_space.study --list
    python -m mjx_space.study NAME [--config F] [--out DIR] [--only LABEL ...] [--resume] [--report-only]
                                   [--dask [SCHEDULER]]
    python -m mjx_space.study NAME --check   # every setting's config, plugins and body at its sizes; nothing written
    python -m mjx_space.study NAME --check --project   # and each setting's cost here, timed at its size
    python -m mjx_space.study NAME --publish FROM --out DIR   # FROM's finished settings into DIR, then DIR's report

Each setting is a sweep into OUT/LABEL (default OUT: runs/study_NAME); a finished one is skipped, an unfinished one
continues with --resume. Before the first run the claims are registered in OUT/registration.json. With --dask each
setting is a task of Dask's distributed scheduler (a LocalCluster on 127.0.0.1 without an address), in a worker process
of its own; a worker that dies is replaced and its task resumes from the checkpoints. The report (OUT/report.md,
report.json, study.png) is made from the files alone (`mjx_space.study.report`). With --publish, the settings finished
in FROM (the folder a study runs into) are copied into OUT without their checkpoints (`mjx_space.study.publish`), with
the registration, and OUT's report written: what a committed study folder holds, while the study runs on.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mjx_space import devices
from mjx_space.choices import EXIT_CONFIG, EXIT_DIVERGED, EXIT_WRITE
from mjx_space.config import ConfigError
from mjx_space.experiments import default_file
from mjx_space.loop import Diverged, check_sweep
from mjx_space.projection import project
from mjx_space.study.data import setting_runs
from mjx_space.study.local import run_local
from mjx_space.study.publish import publish
from mjx_space.study.registration import check_owner, register, state
from mjx_space.study.report import write
from mjx_space.study.spec import Study, get_study, load_studies, parse_study
from mjx_space.sweep import write_failure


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
        "--publish",
        type=Path,
        metavar="FROM",
        help="run nothing: copy the settings finished in FROM (without checkpoints) into --out, then write its report",
    )
    p.add_argument(
        "--check",
        action="store_true",
        help="run nothing: check every setting (config, plugins, body, memory) at its real sizes, write nothing",
    )
    p.add_argument(
        "--project",
        action="store_true",
        help=(
            "with --check: also time one group of each setting at its real size and project its sweep's cost here"
            " (compiles and runs each setting's programs once: minutes a setting on a CPU)"
        ),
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


def check(study: Study, folder: Path, labels: list[str], cost: bool = False) -> list[str]:
    """Each setting through the sweep's own checks (ConfigError naming the setting); its 'ok' line, and with cost its
    sweep's projected time here (`projection.project`), each line printed as it is known. Writes nothing."""
    lines, total = [], 0.0
    for label in labels:
        cfg = study.config(label)
        cfg = cfg.replace(precision=devices.precision_for(cfg.precision))
        try:
            need = check_sweep(
                cfg, folder / label, warn=lambda line: print(f"warning: setting '{label}': {line}", file=sys.stderr)
            )
        except ConfigError as e:
            raise ConfigError(f"setting '{label}': {e}") from None
        line = f"ok: {label}: {cfg.n_runs} runs x {len(cfg.modes)} modes, about {need['total'] / 1e9:.1f} GB of memory"
        if cost:
            p = project(cfg, log=lambda _: None)["projected_s"]
            total += p["total"]
            line += (
                f"; projected here {p['total'] / 60:.1f} min (compile {p['compile']:.0f} s, data {p['data']:.0f} s,"
                f" training {p['train'] / 60:.1f} min, metric {p['metric']:.0f} s)"
            )
        print(line, flush=True)
        lines.append(line)
    if cost:
        line = f"projected here: {total / 60:.1f} min ({total / 3600:.1f} hours) for the {len(labels)} settings in turn"
        print(line)
        lines.append(line)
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


def run_dask(study: Study, folder: Path, labels: list[str], scheduler: str | None, n_workers: int | None) -> None:
    """The settings on Dask (`study.cluster`), whose `distributed` is optional: one line where it is absent."""
    try:
        from mjx_space.study import cluster  # the one import inside a function: an extra that may not be installed
    except ImportError as e:
        if e.name not in ("distributed", "dask"):
            raise
        raise ConfigError('--dask needs Dask\'s distributed: pip install "mjx_space[cluster]"') from None
    cluster.run_dask(study, folder, labels, scheduler, n_workers)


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
        if args.project and not args.check:
            raise ConfigError("--project: only with --check")
        if args.publish is not None:
            if args.out is None or args.check or args.resume or args.dask is not None or args.only:
                raise ConfigError("--publish FROM: with --out DIR, the folder to publish into, and nothing to run")
            for label in publish(study, args.publish, folder):
                print(f"{label}: published into {folder / label}", file=sys.stderr)
            args.report_only = True
        if args.check:
            devices.use_cpu_cores(args.cpu_devices)
            check(study, folder, labels, cost=args.project)
            print(f"ok: study {study.name} can run here ({len(labels)} settings); nothing was written")
            return 0
        if args.report_only and not folder.is_dir():
            raise ConfigError(
                f"--report-only: no study folder {folder} (give the folder the study ran into with --out)"
            )
        if args.report_only and not any(setting_runs(folder / label)[0] for label in study.settings):
            raise ConfigError(
                f"--report-only: {folder} holds no finished run of study '{study.name}' (settings: "
                f"{', '.join(study.settings)}); nothing was written"
            )
        if not args.report_only:
            check_owner(study, folder)
            states = {label: state(study, folder, label) for label in labels}
            if (stuck := [x for x, s in states.items() if s == "unfinished"]) and not args.resume:
                raise ConfigError(f"{folder / stuck[0]}: an unfinished sweep: add --resume to continue it")
            todo = [x for x in labels if states[x] != "finished"]
            for label in labels:
                if states[label] == "finished":
                    print(f"{label}: finished before, skipped", file=sys.stderr)
            if todo:
                if args.dask is None:
                    if args.cpu_devices is not None and args.cpu_devices < 1:
                        raise ConfigError(f"--cpu-devices: expected N >= 1, got {args.cpu_devices}")
                    devices.use_cpu_cores(args.cpu_devices)
                    run_local(study, folder, todo, not args.no_progress)
                else:
                    if args.workers is not None and (args.workers < 1 or args.dask):
                        raise ConfigError("--workers: an integer >= 1, for a local cluster (--dask without an address)")
                    run_dask(study, folder, todo, args.dask or None, args.workers)
            else:  # nothing to run: the registration still takes a claim added or edited since (append-only)
                register(study, folder)
        write(study, folder)
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_CONFIG
    except OSError as e:
        print(f"error: {write_failure(folder, e)}", file=sys.stderr)
        return EXIT_WRITE
    except Diverged as e:
        print(f"error: {e}; finished runs are kept in their settings' checkpoints", file=sys.stderr)
        return EXIT_DIVERGED
    print((folder / "report.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
