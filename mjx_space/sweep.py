"""`python -m mjx_space.sweep`: the command line of a sweep (the loop itself is `mjx_space.loop`)."""

from __future__ import annotations

import argparse
import errno
import os
import sys
import traceback
from pathlib import Path

import jax

from mjx_space import devices
from mjx_space.choices import EXIT_CONFIG, EXIT_DIVERGED, EXIT_FAILED, EXIT_WRITE, first_line
from mjx_space.config import ConfigError
from mjx_space.experiments import default_file, load_config, parse_set
from mjx_space.loop import Diverged, check_sweep, run_sweep
from mjx_space.results import format_summary, rederive
from mjx_space.stats import format_tests


def write_failure(out: Path, error: OSError) -> str:
    """One line for a sweep that could not write: what happened to out, and how to go on."""
    what = error.strerror or type(error).__name__
    if error.errno == errno.ENOSPC:
        if not (out / "checkpoints" / "meta.json").exists():
            return f"{out}: the disk is full ({what}); nothing was written: make room, then run the sweep again"
        return (
            f"{out}: the disk is full ({what}); every checkpoint written before is whole: make room, then add --resume"
        )
    if error.errno in (errno.EROFS, errno.EACCES, errno.EPERM):
        return (
            f"{out}: cannot write there any more ({what}); the checkpoints written before are whole: make it writable,"
            " then add --resume"
        )
    if error.errno == errno.ENOENT or not out.exists():
        return (
            f"{out}: the folder vanished during the sweep ({what}); nothing of it is left to resume: run the sweep"
            " again"
        )
    return f"{out}: cannot write there ({what}); the checkpoints written before are whole: fix it, then add --resume"


def report_only(out: Path) -> int:
    """--report-only: the finished sweep's claims re-derived with today's tests (`results.rederive`), and printed."""

    try:
        results, changed = rederive(out)
    except (FileNotFoundError, KeyError, ValueError) as e:
        print(
            f"error: {e if isinstance(e, FileNotFoundError) else f'{out}/results.json: cannot read its runs ({e})'}",
            file=sys.stderr,
        )
        return EXIT_CONFIG
    print("paired Wilcoxon signed-rank tests of the paper's claims:")
    print(format_tests(results["tests"]))
    print(
        f"{out / 'results.json'}: "
        + (
            "re-derived: today's tests written, the replaced ones kept under tests_rederived"
            if changed
            else "its tests are today's already: nothing written"
        )
    )
    return 0


def parser() -> argparse.ArgumentParser:
    """The command line."""
    p = argparse.ArgumentParser(
        prog="python -m mjx_space.sweep",
        description=(
            "Run (or resume) a sweep: train every run and mode of an experiment, measure D, write results and figures."
        ),
    )
    p.add_argument("--experiment", default="quick", help="experiment name in the config file (default: quick)")
    p.add_argument(
        "--config",
        type=Path,
        default=None,
        help="experiments YAML file (default: ./experiments.yaml if there is one, else the package's)",
    )
    p.add_argument(
        "--set",
        nargs="+",
        action="extend",
        default=[],
        metavar="KEY=VALUE",
        help="change config keys, e.g. --set n_runs=4 dim_h=4 (values read as YAML)",
    )
    p.add_argument("--out", type=Path, default=None, help="output folder (default: runs/EXPERIMENT)")
    p.add_argument("--seed", type=int, default=0, help="PRNG seed (default 0)")
    p.add_argument("--resume", action="store_true", help="continue from the checkpoints in --out")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--traceback", action="store_true", help="on an error, print Python's full traceback too")
    p.add_argument(
        "--check",
        action="store_true",
        help="check the config, its plugins, its body and the memory it needs, then exit 0 (or 2) writing nothing",
    )
    p.add_argument(
        "--report-only",
        action="store_true",
        help=(
            "train nothing: test the claims of the finished sweep in --out again with today's tests, and write "
            "them into its results.json (marked re-derived, with the date) where they differ"
        ),
    )
    p.add_argument(
        "--cpu-devices",
        type=int,
        metavar="N",
        help="CPU cores exposed as JAX devices (default: MJX_SPACE_CPU_DEVICES, else every core)",
    )
    p.add_argument(
        "--no-compile-cache",
        action="store_true",
        help=f"compile every program anew (default: JAX's persistent cache, one folder per CPU; {devices.CACHE_ENV})",
    )
    dist = p.add_argument_group("several hosts (jax.distributed; run the same command on each)")
    dist.add_argument("--coordinator", help="HOST:PORT of process 0, or 'auto' (Slurm, Open MPI, TPU)")
    dist.add_argument("--num-processes", type=int, help="how many processes take part")
    dist.add_argument("--process-id", type=int, help="this process's index, 0 to N-1")
    return p


def main(argv: list[str] | None = None) -> int:
    """Command line entry point."""
    args = parser().parse_args(argv)
    out = args.out or Path("runs") / args.experiment
    if args.report_only:
        return report_only(out)
    try:
        cfg = load_config(args.experiment, args.config or default_file(), parse_set(args.set))
        if args.resume and not (out / "checkpoints" / "meta.json").exists():
            raise ConfigError(f"--resume: no checkpoints in {out / 'checkpoints'}")
        try:
            devices.initialize_distributed(args.coordinator, args.num_processes, args.process_id)
        except ValueError as e:
            raise ConfigError(str(e)) from None
        if args.cpu_devices is not None and args.cpu_devices < 1:
            raise ConfigError(f"--cpu-devices: expected N >= 1, got {args.cpu_devices}")
        if args.no_compile_cache:
            os.environ[devices.CACHE_ENV] = "off"
        devices.use_cpu_cores(args.cpu_devices)
        if args.check:
            need = check_sweep(cfg.replace(precision=devices.precision_for(cfg.precision)), out)
            print(
                f"ok: {args.experiment} can run here ({cfg.n_runs} runs x {len(cfg.modes)} modes, about "
                f"{need['total'] / 1e9:.1f} GB of memory); nothing was written"
            )
            return 0
        results = run_sweep(
            cfg,
            out,
            args.experiment,
            args.seed,
            args.resume,
            progress=not args.no_progress,
            log=lambda line: print(line, file=sys.stderr),
        )
    except ConfigError as e:
        if args.traceback:
            traceback.print_exc()
        print(f"error: {e}", file=sys.stderr)
        return EXIT_CONFIG
    except Diverged as e:
        print(f"error: {e}; finished runs are kept in {out / 'checkpoints'}", file=sys.stderr)
        return EXIT_DIVERGED
    except OSError as e:  # a full disk, a folder made read-only or removed: the checkpoints written before are whole
        print(f"error: {write_failure(out, e)}", file=sys.stderr)
        return EXIT_WRITE
    except Exception as e:  # anything else (a plugin failing inside a run, a bug): one line, the traceback on request
        if args.traceback:
            raise
        print(
            f"error: {first_line(e)} (the checkpoints in {out / 'checkpoints'} are kept; --traceback shows where)",
            file=sys.stderr,
        )
        return EXIT_FAILED
    if devices.is_main():
        print(format_summary(results))
        print("paired Wilcoxon signed-rank tests of the paper's claims:")
        print(format_tests(results["tests"]))
        print(
            f"wall time: {results['timings_s']['total']:.1f} s on {results['devices']} device(s)"
            f"{f' in {jax.process_count()} processes' if jax.process_count() > 1 else ''}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
