"""Figure 2b of an earlier sweep from its median runs: retrain each mode's median run (by D0) and redraw the figures.

    python -m mjx_space.retrain results/paper

Sweeps since 2026-12-17 keep every run's embedding and draw each mode's median run
(`embedding_median.npz`). An earlier sweep kept run 0's only. This retrains the median runs of
its results.json (the recorded config, seed and precision; a run's numbers depend on its seed and
index alone), each in the modes it is drawn for only (`plan`), checks each retrained D0 and D10 against the recorded
one, writes
`embedding_median.npz`, records the comparison as `median_runs_retrained` in results.json and
redraws the figures. Resumable: it checkpoints into FOLDER/median_checkpoints/, removed at the end.

It refuses (exit 1, the folder left as it was) where a drawn run's retrained D0 is off its record by more than
TOLERANCE: then this code, on this CPU in the sweep's precision, does not give that sweep's runs, and the figure
would show runs the sweep did not make.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

from tqdm.auto import tqdm

from mjx_space import devices, plots
from mjx_space.checkpoints import Checkpoints
from mjx_space.choices import EXIT_FAILED
from mjx_space.config import make_config, upgrade_recorded
from mjx_space.files import atomic_write
from mjx_space.ledger import Ledger
from mjx_space.loop import train_group
from mjx_space.results import MEDIAN, embedding_arrays, load, median_embedding, median_runs, npz_bytes, run_records
from mjx_space.run import groups, program

# The paper's drawn runs retrained on another CPU in another precision came within 9% of their records (0.91-1.005x):
# 1.5 lets through five times that spread, and refuses a sweep whose runs the code no longer gives (the precision
# sweep's drawn static and dynamic runs came back at 0.55x and 0.75x on 2026-12-24).
TOLERANCE = 1.5


def off_record(compared: dict, chosen: dict[str, int], tolerance: float = TOLERANCE) -> list[str]:
    """The drawn (mode, run) whose retrained D0 is over `tolerance` x or under 1 / `tolerance` x its record."""
    return [
        f"run {run} {mode}: D0 {compared[str(run)][mode]['D0']['ratio']:.3f}x the recorded"
        for mode, run in chosen.items()
        if not 1 / tolerance <= compared[str(run)][mode]["D0"]["ratio"] <= tolerance
    ]


def plan(chosen: dict[str, int], modes: tuple[str, ...]) -> list[tuple[tuple[str, ...], list[int]]]:
    """Which runs to train in which modes: each drawn run in the modes it is drawn for, the runs of one set of modes
    trained together, the sets in the order of `modes`.

    The modes of a run share its keys (its rooms, motor draws, initial weights and batches), so a mode trained without
    the others gives its losses bit for bit and h to rounding (float32 on an EPYC, 2026-12-24: D0 equal to 7 digits):
    training the three drawn run-modes instead of every mode of the drawn runs costs a third of the data and half the
    training or less.
    """
    by_run: dict[int, list[str]] = {}
    for mode in modes:
        if mode in chosen:
            by_run.setdefault(chosen[mode], []).append(mode)
    sets: dict[tuple[str, ...], list[int]] = {}
    for run in sorted(by_run):
        sets.setdefault(tuple(by_run[run]), []).append(run)
    return sorted(sets.items(), key=lambda item: [modes.index(m) for m in item[0]])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m mjx_space.retrain", description=__doc__.split("\n")[0])
    parser.add_argument("folder", type=Path, help="a finished sweep (results.json)")
    args = parser.parse_args(argv)
    devices.use_cpu_cores()

    results, _ = load(args.folder)
    cfg = make_config(upgrade_recorded(results["config"]))
    chosen = median_runs(results["runs"], cfg.modes)
    todo = plan(chosen, cfg.modes)
    if cfg.precision == "bfloat16" and not devices.bf16_native():
        print(
            f"warning: {args.folder} ran in bfloat16, which this CPU emulates: its products round otherwise than an "
            "AMX Xeon's or a GPU's, so a drawn run may come back off its record (retrain it on the kind of machine "
            "it ran on)",
            file=sys.stderr,
        )
    group = devices.group_size(cfg.runs_per_step)
    identity = {
        "folder": str(args.folder),
        "plan": [[list(modes), runs] for modes, runs in todo],
        "config": cfg.to_dict(),
        "seed": results["seed"],
    }
    Ledger(args.folder / "median_checkpoints", identity, devices.is_main()).check_identity()
    ckpt = Checkpoints(args.folder / "median_checkpoints")
    recorded = {(r["run"], r["mode"]): r for r in results["runs"]}
    per_run: dict[int, dict] = {}
    compared: dict[str, dict] = {}
    n_groups = sum(len(groups(len(runs), group)) for _, runs in todo)
    bar = tqdm(total=n_groups * cfg.n_epochs, unit="epoch", desc="median runs", file=sys.stderr)
    g = 0
    for modes, drawn in todo:
        prog = program(make_config({**cfg.to_dict(), "modes": list(modes)}), group)
        for slots, real in groups(len(drawn), group):
            runs = [drawn[i] for i in slots]
            metrics, curve, _ = train_group(
                prog, ckpt, g, runs, results["seed"], bar, lambda line: print(line, file=sys.stderr)
            )
            g += 1
            for i in range(real):
                per_run.setdefault(runs[i], {}).update(embedding_arrays(modes, metrics, i))
                for rec in run_records([runs[i]], modes, {k: v[[i]] for k, v in metrics.items()}, curve[[i]]):
                    old = recorded[rec["run"], rec["mode"]]
                    compared.setdefault(str(rec["run"]), {})[rec["mode"]] = {
                        k: {"recorded": old[k], "retrained": rec[k], "ratio": rec[k] / old[k]} for k in ("D0", "D10")
                    }
    bar.close()
    ckpt.close()
    off = off_record(compared, chosen)
    if off:
        shutil.rmtree(args.folder / "median_checkpoints")
        within = [
            f"run {run} {mode} {compared[str(run)][mode]['D0']['ratio']:.3f}x"
            for mode, run in chosen.items()
            if 1 / TOLERANCE <= compared[str(run)][mode]["D0"]["ratio"] <= TOLERANCE
        ]
        print(
            f"error: {args.folder}: the retrained runs are not the recorded ones ({'; '.join(off)}; allowed: within "
            f"{TOLERANCE}x; within it: {', '.join(within) or 'none'}): this code, on this CPU in {cfg.precision}, does "
            "not give that sweep's runs; nothing written",
            file=sys.stderr,
        )
        return EXIT_FAILED
    results["median_runs"] = chosen
    results["median_runs_retrained"] = {
        "cpu": devices.cpu_info()["model"],
        "precision": cfg.precision,
        "devices": group,
        "runs": compared,
    }
    embedding = median_embedding(per_run, chosen)
    atomic_write(args.folder / "results.json", json.dumps(results, indent=1))
    atomic_write(args.folder / MEDIAN, npz_bytes(embedding))
    for path in plots.save_all(args.folder, results, embedding):
        print(path)
    for run, modes in compared.items():
        for mode, d in modes.items():
            print(
                f"run {run} {mode}: "
                + ", ".join(
                    f"{k} recorded {v['recorded']:.5f}, retrained {v['retrained']:.5f} ({v['ratio']:.3f}x)"
                    for k, v in d.items()
                )
            )
    shutil.rmtree(args.folder / "median_checkpoints")
    return 0


if __name__ == "__main__":
    sys.exit(main())
