"""A study's figures: study.png (every claim's paired ratio and interval), runs.png (every run of each figure measure)
and path.png (h through a switch of worlds)."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import FixedLocator, FuncFormatter, LogLocator, MaxNLocator, NullFormatter

from mjx_space.plots import PATH_FILE, lifetime_figure, save
from mjx_space.study.data import StudyData
from mjx_space.study.spec import Study
from mjx_space.study.tables import PerRun, modes_run, settings_run

NICE = (
    0.01,
    0.02,
    0.05,
    0.1,
    0.2,
    0.3,
    0.5,
    0.7,
    0.8,
    0.9,
    1,
    1.1,
    1.25,
    1.5,
    2,
    3,
    5,
    10,
    20,
    50,
    100,
)  # study.png's ticks


def claims_figure(res: dict, path: Path) -> None:
    """study.png: every claim's Hodges-Lehmann estimate with its 95% interval and the null's line, coloured by verdict:
    the paired ratios on a log scale, and below them, where a measure can be negative, the paired differences."""
    tested = [t for t in res["claims"] + res["explore"] if "hl" in t]
    panels = [
        (kind, rows) for kind in ("log_ratio", "difference") if (rows := [t for t in tested if t["estimate"] == kind])
    ] or [("log_ratio", [])]
    heights = [max(len(rows), 2) for _, rows in panels]
    fig, axes = plt.subplots(
        len(panels),
        1,
        figsize=(9, 0.32 * max(sum(heights), 4) + 1.2 + 0.5 * (len(panels) - 1)),
        constrained_layout=True,
        gridspec_kw={"height_ratios": heights},
        squeeze=False,
    )
    for ax, (kind, rows) in zip(axes[:, 0], panels, strict=True):
        _claims_panel(ax, rows, res, log=kind == "log_ratio")
    axes[0, 0].set_title(
        f"{res['study']}: green shown, red not shown (Holm, p < {res['alpha']:g}), grey exploratory or not testable",
        fontsize=9,
    )
    save(fig, path)


def _claims_panel(ax, rows: list[dict], res: dict, log: bool) -> None:
    """One panel of study.png: rows' estimates and intervals, as ratios (log) or differences (linear, null 0)."""
    colour = {"shown": "tab:green", "not shown": "tab:red"}
    scale = math.exp if log else float
    for i, t in enumerate(rows):
        y = len(rows) - 1 - i
        lo, hi = (scale(v) if math.isfinite(v) else None for v in (t["hl_low"], t["hl_high"]))
        c = colour.get(t["verdict"], "0.55")
        mid = scale(t["hl"])
        ends = [1e-3 if log else mid, 1e3 if log else mid]  # an unbounded side: far off on a log axis, else not drawn
        ends = [ends[0] if lo is None else lo, ends[1] if hi is None else hi]
        ax.plot(ends, [y, y], color=c, lw=2, solid_capstyle="butt")
        ax.plot(mid, y, "o", color=c, ms=5)
        if not log:
            nulls = [0.0]
        elif t["direction"] == "equivalent":
            nulls = t["bounds"]
        else:
            nulls = [t["margin"] if t["direction"] == "at_most" else 1.0]
        for null in nulls:
            ax.plot([null, null], [y - 0.4, y + 0.4], color="k", lw=1)
    n_confirm = sum(t in res["claims"] for t in rows)
    if 0 < n_confirm < len(rows):
        ax.axhline(len(rows) - n_confirm - 0.5, color="0.3", ls="--", lw=0.8)
        ax.text(
            0.99,
            len(rows) - n_confirm - 0.5,
            "registered above, exploratory below",
            ha="right",
            va="center",
            fontsize=7,
            color="0.3",
            bbox={"fc": "white", "ec": "none", "pad": 1},  # on the dashed line, between the rows' intervals
            transform=ax.get_yaxis_transform(),
        )
    ax.set_yticks(range(len(rows)), [t["label"] for t in reversed(rows)], fontsize=7)
    if not rows:
        _empty(ax, "no claim tested yet: the settings it compares have not run")
    if log:
        ax.set_xscale("log")
        lo, hi = ax.get_xlim()
        nice = []
        for t in (t for t in NICE if lo <= t <= hi):  # no two ticks closer than a twelfth of the axis (log scale)
            if not nice or math.log(t / nice[-1]) >= math.log(hi / lo) / 12:
                nice.append(t)
        ax.xaxis.set_major_locator(FixedLocator(nice) if 3 <= len(nice) <= 12 else LogLocator(subs=(1.0, 2.0, 5.0)))
        ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_xlabel("a / b, paired: Hodges-Lehmann estimate and 95% interval (black tick: the claim's bound)")
    else:
        ax.set_xlabel("a - b, paired (a measure that can be negative): Hodges-Lehmann estimate and 95% interval")
    ax.grid(axis="x", alpha=0.3, which="both")


def path_figure(study: Study, folder: Path, data: StudyData) -> None:
    """path.png: h through the switch of worlds in every setting whose schedule left run 0's path
    (`plots.lifetime_figure`).
    """
    settings = {}
    for label in study.settings:
        file, runs = folder / label / PATH_FILE, data[label].runs
        if file.is_file() and runs and "path_D0" in runs[0]:
            with np.load(file) as z:
                settings[label] = (runs, dict(z))
    if settings and all(int(s[1]["switch"]) >= 0 for s in settings.values()):
        save(lifetime_figure(settings, study.config(next(iter(settings))).modes[0]), folder / "path.png")


def _empty(ax, line: str) -> None:
    """A panel with nothing to draw says why, rather than being left blank."""
    ax.text(0.5, 0.5, line, ha="center", va="center", fontsize=8, color="0.35", transform=ax.transAxes)
    ax.set_yticks([])


def runs_figure(data: StudyData, measures: tuple[str, ...], per_run: PerRun, path: Path, title: str) -> None:
    """runs.png: each measure of every run per mode and setting (a row per measure, a column per mode; a panel per row
    past 9 settings), a run's values joined across the settings, medians as bars; a log axis for a positive measure
    spanning over a factor of 3."""
    labels = settings_run(data)
    modes = list(dict.fromkeys(m for label in labels for m in modes_run(data, label)))
    wide = len(labels) <= 9  # a column per mode; more settings: every panel a row of its own
    panels = [(measure, mode) for measure in measures for mode in modes]
    rows, cols = (len(measures), len(modes)) if wide else (len(panels), 1)
    fig, axes = plt.subplots(
        rows,
        cols,
        figsize=(max(3.2 * cols, 0.5 * len(labels) * cols) + 1, 2.6 * rows + 0.8),
        squeeze=False,
        constrained_layout=True,
    )
    for ax, (measure, mode) in zip(axes.ravel(), panels):
        got = {
            label: {r: v for r, v in per_run(label, mode, measure).items() if np.isfinite(v)}
            for label in labels
            if mode in modes_run(data, label)
        }
        xs = {label: k for k, label in enumerate(labels)}
        every = sorted({r for v in got.values() for r in v})
        jitter = dict(zip(every, np.linspace(-0.15, 0.15, len(every)) if len(every) > 1 else [0.0]))
        for run in every:
            pts = [(xs[label] + jitter[run], v[run]) for label, v in got.items() if run in v]
            ax.plot(*zip(*pts), color="0.82", lw=0.7, zorder=1)
        values = [v for g in got.values() for v in g.values()]
        for label, v in got.items():
            if v:
                ax.scatter([xs[label] + jitter[r] for r in v], list(v.values()), s=10, color="C0", zorder=2)
                ax.hlines(np.median(list(v.values())), xs[label] - 0.3, xs[label] + 0.3, color="k", lw=2, zorder=3)
        if values and min(values) > 0 and max(values) > 3 * min(values):
            ax.set_yscale("log")
            ax.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
            ax.yaxis.set_major_formatter(FuncFormatter(lambda y, _: f"{y:g}"))
            ax.yaxis.set_minor_formatter(NullFormatter())
        elif values and all(float(v).is_integer() for v in values):
            ax.yaxis.set_major_locator(MaxNLocator(integer=True))
        if not values:
            _empty(ax, "no value yet: no setting run so far records it")
        ax.set_xticks(range(len(labels)), labels, rotation=35, ha="right", fontsize=7)
        ax.set_xlim(-0.6, len(labels) - 0.4)
        ax.set_title(f"{mode}: {measure}", fontsize=9)
        ax.grid(axis="y", alpha=0.3)
    fig.suptitle(title, fontsize=9)
    save(fig, path)
