"""When has h emerged? The criterion of the emergence map, and each committed setting's emergence rate.

    python -m mjx_space.emergence docs/controls docs/dimension_estimators/planar ...

(a study's folder stands for each of its finished settings.) The figures of a grid study:

    python -m mjx_space.emergence docs/emergence_map --map dim_h lr encoder_hidden
    python -m mjx_space.emergence docs/emergence_curve --curve      # and least_exploration.json

A run's h has *emerged* in a mode when both hold:
1. its D0 is below the chance level of its own architecture: the CHANCE_PERCENTILE-th percentile of the D0 that the
   same runs (the setting's seed and run indices) give at their initial weights, the `untrained` control, which needs
   no exploration and no training, so every setting (every cell of a grid) has its own (the sensory autoencoder's is
   its own head's at its initial weights, on the pictures its evaluation reads);
2. h is flat, of the dimension of the sensor's space: TwoNN's estimate of h's dimension on the run's motor sample
   (threshold-free: the ratio of each point's two nearest neighbours' distances) within FLAT_TOLERANCE of the
   dimension of p (TwoNN of p on the same sample, rounded to the nearest integer).

FLAT_TOLERANCE is half a dimension: the nearest integer to h's estimate is p's dimension. The rate over a setting's
runs comes with its Wilson 95% interval (`inference.rate`). Each setting's chance level is written beside its results
(`chance.json`) the first time, since it compiles the network's evaluation.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import NamedTuple

import jax
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import LogNorm
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

from mjx_space import devices
from mjx_space.config import Config, make_config, upgrade_recorded
from mjx_space.files import atomic_write
from mjx_space.inference import rate
from mjx_space.plots import COLOURS, save
from mjx_space.run import run_key
from mjx_space.shape import of_sweep
from mjx_space.train import make_train, reads_sensations

CHANCE_PERCENTILE = 5.0
FLAT_TOLERANCE = 0.5
CHANCE = "chance.json"
# The curve's report: the least exploration whose median D0 is within WITHIN x the paper-size cell's. 1.25 is the
# paper's "as low as" (the sweep's claim D10 nominal <= 1.25 x static), the margin the curve's issue named; a reported
# number, not a registered claim.
WITHIN = 1.25
PAPER_TOTAL = 10 * 10_000  # the paper's exploration: ten rooms of 10,000 transitions
LEAST = "least_exploration.json"


def chance_d0(cfg: Config, seed: int, n_runs: int) -> np.ndarray:
    """D0 of each run's initial weights (runs 0..n_runs-1 of seed): what the `untrained` control records, without
    its exploration; for an objective whose h reads sensations (the sensory autoencoder), its own head at its initial
    weights on the run's views, pooled as its runs are."""
    sensed = reads_sensations(cfg)
    cfg = cfg.replace(modes=[cfg.modes[0]]) if sensed else cfg.replace(modes=[cfg.modes[0]], objective="untrained")
    train = make_train(cfg)
    start, evaluate = train.start, train.evaluate

    def d0(k):
        return evaluate(jax.tree.map(lambda x: x[0], start(k).params), train.views(k) if sensed else None)["D0"]

    keys = jax.numpy.stack([run_key(seed, run) for run in range(n_runs)])
    return np.asarray(jax.jit(jax.vmap(d0))(keys), np.float64)


def threshold(d0_untrained: np.ndarray) -> float:
    """The chance level a trained run's D0 must be below: the CHANCE_PERCENTILE-th percentile of the untrained D0."""
    return float(np.percentile(np.asarray(d0_untrained, np.float64), CHANCE_PERCENTILE))


def emerged(d0: float, twonn_h: float, twonn_p: float, chance: float) -> bool:
    """The criterion for one run and mode: D0 below the chance level and h of p's dimension by TwoNN."""
    return bool(d0 < chance and abs(twonn_h - round(twonn_p)) < FLAT_TOLERANCE)


def chance_of(folder: Path) -> dict:
    """A finished setting's chance level: read from its CHANCE file, else computed from its results' config, seed and
    run count and written there."""
    folder = Path(folder)
    if (folder / CHANCE).exists():
        return json.loads((folder / CHANCE).read_text())
    results = json.loads((folder / "results.json").read_text())
    cfg = make_config(upgrade_recorded(results["config"]))
    d0 = chance_d0(cfg, int(results["seed"]), cfg.n_runs)
    out = {"percentile": CHANCE_PERCENTILE, "threshold": threshold(d0), "d0_untrained": d0.tolist()}
    atomic_write(folder / CHANCE, json.dumps(out) + "\n")
    return out


def of_setting(folder: Path, chance: float | None = None) -> dict[str, dict]:
    """{mode: rate(...) with the threshold and each run's verdict} of a finished setting that keeps every run's h."""
    folder = Path(folder)
    results = json.loads((folder / "results.json").read_text())
    modes = tuple(dict.fromkeys(r["mode"] for r in results["runs"]))
    shape = of_sweep(folder, modes)
    if shape is None:
        raise ValueError(f"{folder}: keeps no run's h (neither {folder / 'runs_h.npz'} nor its checkpoints)")
    chance = chance_of(folder)["threshold"] if chance is None else chance
    out = {}
    for mode in modes:
        verdicts = {}
        for r in results["runs"]:
            if r["mode"] != mode:
                continue
            ids = shape[str(r["run"])][mode]
            verdicts[r["run"]] = emerged(r["D0"], ids["id_twonn_h"], ids["id_twonn_p"], chance)
        out[mode] = rate(sum(verdicts.values()), len(verdicts)) | {"threshold": chance, "runs": verdicts}
    return out


def settings(folder: Path) -> list[Path]:
    """The finished settings a folder names: itself if it holds results, else each of its folders that does."""
    if (folder / "results.json").exists():
        return [folder]
    inside = sorted(f for f in folder.glob("*/") if (f / "results.json").exists()) if folder.is_dir() else []
    if not inside:
        raise ValueError(f"{folder}: not a finished setting or study (no results.json in it or its folders)")
    return inside


class Cell(NamedTuple):
    """One finished setting as the table and the figures read it: its folder, config, runs and each mode's rate."""

    folder: Path
    config: dict
    runs: list[dict]
    rates: dict[str, dict]

    @property
    def label(self) -> str:
        """The setting's label: its folder's name."""
        return self.folder.name


def cells(folder: Path) -> list[Cell]:
    """Every finished setting that a folder names (`settings`) with its emergence rates (its chance level computed
    where it has none)."""
    out = []
    for f in settings(Path(folder)):
        rates = of_setting(f)  # first: a folder without every run's h says so in one line
        results = json.loads((f / "results.json").read_text())
        out.append(Cell(f, results["config"], results["runs"], rates))
    return out


def median_d0(cell: Cell, mode: str) -> tuple[float, float, float]:
    """The cell's mode's D0: its median and its quartiles."""
    d0 = [r["D0"] for r in cell.runs if r["mode"] == mode]
    q1, q2, q3 = np.percentile(d0, [25, 50, 75])
    return float(q2), float(q1), float(q3)


def _value(v) -> str:
    return "x".join(map(str, v)) if isinstance(v, list) else f"{v:g}" if isinstance(v, float) else str(v)


def map_figure(found: list[Cell], rows: str, cols: str, panels: str | None = None, mode: str = "nominal"):
    """The emergence map: for each value of `panels` (a key the cells differ in, or none), a heatmap of the emergence
    rate over rows x cols with each cell's hits, rate and Wilson 95% interval written in it, above one of its median D0;
    a cell not run yet is left grey."""
    grid = [c for c in found if all(k in c.config for k in (rows, cols) + ((panels,) if panels else ()))]
    if not grid:
        raise ValueError(f"no finished setting has the keys {rows!r} and {cols!r}")
    keys = lambda k: sorted({json.dumps(c.config[k]) for c in grid}, key=lambda v: json.loads(v))  # noqa: E731
    row_v, col_v = keys(rows), keys(cols)
    panel_v = keys(panels) if panels else [None]
    fig, axes = plt.subplots(2, len(panel_v), figsize=(4.2 * len(panel_v), 7.4), squeeze=False)
    d0_all = [median_d0(c, mode)[0] for c in grid]
    norm = LogNorm(min(d0_all), max(max(d0_all), min(d0_all) * 1.01))
    for j, pv in enumerate(panel_v):
        rate_m = np.full((len(row_v), len(col_v)), np.nan)
        d0_m = np.full_like(rate_m, np.nan)
        text = {}
        for c in grid:
            if pv is not None and json.dumps(c.config[panels]) != pv:
                continue
            i, k = row_v.index(json.dumps(c.config[rows])), col_v.index(json.dumps(c.config[cols]))
            r = c.rates[mode]
            rate_m[i, k], d0_m[i, k] = r["rate"], median_d0(c, mode)[0]
            text[i, k] = (f"{r['hits']}/{r['n']}\n[{r['low']:.2f}, {r['high']:.2f}]", f"{d0_m[i, k]:.3g}")
        for a, (m, cmap, kw) in enumerate(
            ((rate_m, "viridis", {"vmin": 0.0, "vmax": 1.0}), (d0_m, "magma_r", {"norm": norm}))
        ):
            ax = axes[a, j]
            ax.set_facecolor("0.85")
            im = ax.imshow(np.ma.masked_invalid(m), cmap=cmap, aspect="auto", **kw)
            for (i, k), t in text.items():
                r, g, b, _ = im.cmap(im.norm(m[i, k]))
                dark = 0.299 * r + 0.587 * g + 0.114 * b < 0.5
                ax.text(k, i, t[a], ha="center", va="center", fontsize=8, color="white" if dark else "black")
            for i in range(len(row_v)):
                for k in range(len(col_v)):
                    if (i, k) not in text:
                        ax.text(k, i, "not run", ha="center", va="center", fontsize=7, color="0.4")
            ax.set_xticks(range(len(col_v)), [_value(json.loads(v)) for v in col_v], fontsize=8)
            ax.set_yticks(range(len(row_v)), [_value(json.loads(v)) for v in row_v], fontsize=8)
            ax.set_xlabel(cols)
            ax.set_ylabel(rows)
            what = "emerged runs [Wilson 95%]" if a == 0 else "median D0"
            ax.set_title(f"{what}" + (f"\n{panels} {_value(json.loads(pv))}" if pv is not None else ""), fontsize=9)
            bar = fig.colorbar(im, ax=ax, shrink=0.8, label="emergence rate" if a == 0 else "median D0 (log)")
            if a == 1:  # plain numbers on the log scale's ticks, not powers of ten
                decades = math.log10(norm.vmax / norm.vmin)  # about four to eight labelled ticks whatever the range
                subs = (1.0, 1.5, 2.0, 3.0, 5.0, 7.0) if decades < 1 else (1.0, 2.0, 5.0) if decades < 2.5 else (1.0,)
                bar.ax.yaxis.set_major_locator(LogLocator(subs=subs))
                bar.ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
                bar.ax.yaxis.set_minor_formatter(NullFormatter())
    fig.suptitle(f"The emergence map ({mode}): D0 below the untrained chance level and h flat by TwoNN", fontsize=10)
    fig.tight_layout()
    return fig


def total_transitions(cell: Cell) -> int:
    """A cell's exploration: its rooms x its transitions a room."""
    return cell.config["n_rooms"] * cell.config["n_transitions"]


def least_exploration(found: list[Cell], within: float = WITHIN, reference: int = PAPER_TOTAL) -> dict[str, dict]:
    """For each mode, the least total transitions on the curve's line (the grid's cells, labels with '=') from which
    every cell's median D0 stays within `within` x that of the line's cell at `reference` total transitions; None where
    no cell of the line is. A dip below the bound followed by a cell over it does not count: the bound must hold from
    there on."""
    line = sorted((c for c in found if "=" in c.label), key=total_transitions)
    at = [c for c in line if total_transitions(c) == reference]
    if len(at) != 1:
        raise ValueError(f"the curve's line has {len(at)} cells at {reference:,} transitions; it needs one")
    modes = list(dict.fromkeys(r["mode"] for c in line for r in c.runs))
    out = {}
    for mode in modes:
        bound = within * median_d0(at[0], mode)[0]
        medians = {total_transitions(c): median_d0(c, mode)[0] for c in line}
        least = None
        for total in sorted(medians, reverse=True):
            if medians[total] > bound:
                break
            least = total
        out[mode] = {"least_transitions": least, "bound": bound, "within": within, "reference": reference}
        out[mode]["medians"] = {str(k): v for k, v in medians.items()}
    return out


def curve_figure(found: list[Cell], x: str = "transitions"):
    """The exploration curve: each mode's median D0 (quartiles shaded) against the total transitions (n_rooms x
    n_transitions, log), a line through the grid's cells (labels with '=') and a marker for each named setting, the
    cells' chance level drawn across (a named setting's modes nudged apart in x, 6% a mode)."""
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    total = total_transitions
    grid = sorted((c for c in found if "=" in c.label), key=total)
    named = [c for c in found if "=" not in c.label]
    modes = list(dict.fromkeys(r["mode"] for c in found for r in c.runs))
    markers = "sD^v<>ph"
    for j, mode in enumerate(modes):
        colour = COLOURS.get(mode, None)
        nudge = 1.0 + 0.06 * (j - (len(modes) - 1) / 2)  # the named settings' modes side by side
        if grid:
            xs = [total(c) for c in grid]
            med = np.array([median_d0(c, mode) for c in grid])
            ax.plot(xs, med[:, 0], "o-", color=colour, label=mode, lw=1.5, ms=4)
            ax.fill_between(xs, med[:, 1], med[:, 2], color=colour, alpha=0.2, lw=0)
        for n, c in enumerate(named):
            if not any(r["mode"] == mode for r in c.runs):
                continue
            m, lo, hi = median_d0(c, mode)
            ax.errorbar(
                total(c) * nudge,
                m,
                [[m - lo], [hi - m]],
                fmt=markers[n % len(markers)],
                color=colour,
                mfc="none",
                ms=6,
                label=f"{c.label}" if mode == modes[0] else None,
                capsize=2,
            )
    levels = sorted({c.rates[modes[0]]["threshold"] for c in found})
    ax.axhline(levels[0], color="0.3", ls="--", lw=1, label=f"chance (untrained 5th pct), {levels[0]:.3f}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(f"total {x} (rooms x transitions a room)")
    ax.set_ylabel("D0 (median, quartiles shaded)")
    ax.set_title("How much exploration does space take? (gradient steps held at the paper's on the line)", fontsize=9)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.grid(alpha=0.3, which="both")
    return fig


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m mjx_space.emergence", description=__doc__.split("\n")[0])
    parser.add_argument("folders", type=Path, nargs="+", help="finished settings that keep every run's h")
    parser.add_argument(
        "--map",
        nargs="+",
        metavar="KEY",
        help="ROWS COLS [PANELS]: also write FOLDER/emergence_map.png, the rates and median D0 over those config keys",
    )
    parser.add_argument(
        "--curve", action="store_true", help="also write FOLDER/emergence_curve.png, D0 against exploration"
    )
    parser.add_argument("--mode", default="nominal", help="the mode the map shows (default nominal)")
    args = parser.parse_args(argv)
    if args.map is not None and not 2 <= len(args.map) <= 3:
        parser.error("--map: ROWS COLS [PANELS], two or three config keys")
    if (args.map or args.curve) and len(args.folders) != 1:
        parser.error("--map and --curve draw one study's folder")
    devices.use_cpu_cores()
    print(f"{'setting':40s} {'mode':8s} {'chance D0':>9s} {'emerged':>8s} {'rate [Wilson 95%]':>22s}")
    try:
        found = [c for given in args.folders for c in cells(given)]
        for c in found:
            for mode, r in c.rates.items():
                interval = f"{r['rate']:.2f} [{r['low']:.2f}, {r['high']:.2f}]"
                print(
                    f"{str(c.folder):40s} {mode:8s} {r['threshold']:9.4f} {r['hits']:>4d}/{r['n']:<3d} {interval:>22s}"
                )
        if args.map or args.curve:
            if args.map:
                print(
                    "wrote", save(map_figure(found, *args.map, mode=args.mode), args.folders[0] / "emergence_map.png")
                )
            if args.curve:
                print("wrote", save(curve_figure(found), args.folders[0] / "emergence_curve.png"))
                least = least_exploration(found)
                for mode, r in least.items():
                    amount = f"{r['least_transitions']:,}" if r["least_transitions"] is not None else "none"
                    print(
                        f"{mode}: the least exploration whose median D0 stays within {r['within']} x that at "
                        f"{r['reference']:,} transitions ({r['bound']:.4f}): {amount} transitions"
                    )
                atomic_write(args.folders[0] / LEAST, json.dumps(least, indent=1))
                print("wrote", args.folders[0] / LEAST)
    except (OSError, ValueError, KeyError) as e:
        print(str(e).splitlines()[0], file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
