"""The tables and the runs figure of a study's report beyond its claims: medians per setting, the claims within each
setting as a grid, and the tables a study asks for by name (`tables:`): changes, directions, split, wrap, height.

Each takes the report's data (every setting's run records and shape measures, read from its files) and returns
(its part of report.json, its lines of report.md); nothing here runs a sweep or tests a claim.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from mjx_space import shape
from mjx_space.results import DIM_SHARE, FLAT, dimension_count, participation_ratio
from mjx_space.study.data import StudyData

PerRun = Callable[[str, str, str], dict[int, float]]  # (setting, mode, measure) -> {run: value}


def modes_run(data: StudyData, label: str) -> list[str]:
    """The modes of a setting that have runs."""
    return [m for m in data[label].modes if any(r["mode"] == m for r in data[label].runs)]


def settings_run(data: StudyData) -> list[str]:
    """The settings that have runs."""
    return [label for label, s in data.settings.items() if s.runs]


def medians(data: StudyData) -> tuple[dict, list[str]]:
    """Per setting and mode: D0 and D10 median [q25, q75], h's centred singular values (medians), sv3 / sv2, the runs
    whose h is flat, h's and p's dimension (the count over a tenth of the first, the participation ratio)."""
    out, lines = (
        {},
        [
            (
                "| setting | mode | runs | D0 median [q25, q75] | D10 median [q25, q75] | h: centred singular values |"
                " sv3 / sv2 of h | h flat | dim h (count, PR) | dim p (count, PR) | runs with dim h = dim p |"
            ),
            "|---|---|---|---|---|---|---|---|---|---|---|",
        ],
    )
    for label in settings_run(data):
        for mode in modes_run(data, label):
            recs = [r for r in data[label].runs if r["mode"] == mode]
            e = out.setdefault(label, {})[mode] = {"runs": len(recs)}
            for key in ("D0", "D10"):
                x = np.array([r[key] for r in recs], float)
                e[key] = {
                    "median": float(np.median(x)),
                    "q25": float(np.quantile(x, 0.25)),
                    "q75": float(np.quantile(x, 0.75)),
                }
            sv_h = [r["sv_h"] for r in recs if "sv_h" in r]
            if len(sv_h) == len(recs) and len({len(s) for s in sv_h}) == 1:
                e["sv_h"] = [float(v) for v in np.median(np.array(sv_h), 0)]
                e["sv3_sv2"] = float(np.median([s[2] / s[1] if len(s) > 2 else 0.0 for s in sv_h]))
                e["flat"] = int(sum(len(s) > 2 and s[2] < FLAT * s[1] for s in sv_h))
                e["dim_h_count"] = float(np.median([dimension_count(s) for s in sv_h]))
                e["dim_h_pr"] = float(np.median([participation_ratio(s) for s in sv_h]))
            if all("sv_p" in r for r in recs):
                e["dim_p_count"] = float(np.median([dimension_count(r["sv_p"]) for r in recs]))
                e["dim_p_pr"] = float(np.median([participation_ratio(r["sv_p"]) for r in recs]))
                if "sv_h" in e:
                    e["dim_h_is_dim_p"] = int(
                        sum(dimension_count(r["sv_h"]) == dimension_count(r["sv_p"]) for r in recs)
                    )
            cell = lambda d: f"{d['median']:.4f} [{d['q25']:.4f}, {d['q75']:.4f}]"
            sv = ", ".join(f"{v:.0f}" if v >= 100 else f"{v:.3g}" for v in e["sv_h"]) if "sv_h" in e else "-"
            dims = (
                f"{e['dim_h_count']:.0f}, {e['dim_h_pr']:.2f}" if "sv_h" in e else "-",
                f"{e['dim_p_count']:.0f}, {e['dim_p_pr']:.2f}" if "dim_p_count" in e else "-",
            )
            lines.append(
                f"| {label} | {mode} | {len(recs)} | {cell(e['D0'])} | {cell(e['D10'])} | {sv} | "
                + (f"{e['sv3_sv2']:.3f} | {e['flat']} of {len(recs)}" if "sv_h" in e else "- | -")
                + f" | {dims[0]} | {dims[1]} | "
                + (f"{e['dim_h_is_dim_p']} of {len(recs)} |" if "dim_h_is_dim_p" in e else "- |")
            )
    return out, lines


def _pattern(t: dict) -> str | None:
    """A claim within one setting as its column: 'D0 nominal < static' (None for a claim across settings)."""
    (la, ma), (lb, mb) = (t["a"].rpartition("/")[::2], t["b"].rpartition("/")[::2])
    if la != lb:
        return None
    rel = (
        f"<= {t['margin']:g} x"
        if t["direction"] == "at_most"
        else f"within [{t['bounds'][0]:g}, {t['bounds'][1]:g}] x"
        if t["direction"] == "equivalent"
        else {"less": "<", "greater": ">", "differs": "vs"}[t["direction"]]
    )
    return f"{t['measure']} {ma} {rel} {mb}"


def within(tests: list[dict], registered: bool, order: list[str]) -> tuple[dict, list[str]]:
    """The claims whose two sides are one setting's modes, as a grid: a row per setting, a column per comparison; a
    registered claim's cell its verdict and Holm p (bold where not shown), an exploratory one's its raw p."""
    grid: dict[str, dict[str, dict]] = {}
    for t in tests:
        if (col := _pattern(t)) is not None and t.get("p") is not None:
            grid.setdefault(t["a"].rpartition("/")[0], {})[col] = t
    grid = {label: grid[label] for label in order if label in grid}
    cols = list(dict.fromkeys(c for t in tests if (c := _pattern(t)) is not None))
    cols = [c for c in cols if any(c in row for row in grid.values())]
    if not grid:
        return {}, []

    def cell(t: dict | None) -> str:
        if t is None:
            return ""
        if not registered:
            return f"{t['p']:.2g}"
        word = t["verdict"] if t["verdict"] == "shown" else f"**{t['verdict']}**"
        return f"{word} ({t['p_adjusted']:.2g})"

    lines = ["| setting | " + " | ".join(cols) + " |", "|---|" + "---|" * len(cols)]
    lines += [f"| {label} | " + " | ".join(cell(row.get(c)) for c in cols) + " |" for label, row in grid.items()]
    return {
        label: {c: t.get("p_adjusted" if registered else "p") for c, t in row.items()} for label, row in grid.items()
    }, lines


def changes(data: StudyData, per_run: PerRun) -> tuple[dict, list[str]]:
    """Each setting's median paired change (setting minus the first setting) of D0 and D10 per mode; 'same runs' where
    the setting does not touch that mode and its numbers equal the first's."""
    labels = settings_run(data)
    if len(labels) < 2:
        return {}, []
    first = labels[0]
    cols = [(mode, m) for mode in modes_run(data, first) for m in ("D0", "D10")]
    out, lines = (
        {},
        [
            f"| setting minus {first} | " + " | ".join(f"{mode} {m}" for mode, m in cols) + " |",
            "|---|" + "---|" * len(cols),
        ],
    )
    for label in labels[1:]:
        cells = []
        for mode, m in cols:
            a, b = per_run(label, mode, m), per_run(first, mode, m)
            runs = sorted(set(a) & set(b))
            if not runs:
                cells.append("")
                continue
            d = np.array([a[r] - b[r] for r in runs])
            same = bool(np.all(d == 0))
            out.setdefault(label, {})[f"{mode} {m}"] = {"median_change": float(np.median(d)), "same_runs": same}
            cells.append("same runs" if same else f"{np.median(d):+.4f}")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return out, lines


def directions(data: StudyData) -> tuple[dict, list[str]]:
    """Per setting and mode, each of h's principal directions past the second (medians over the runs): its singular
    value over the first, the R^2 of its coordinate on an affine function of p, on a cubic in p, on a cubic in p's (x,
    y), and the runs in which it counts in dim h with an affine R^2 under a half."""
    out, lines = (
        {},
        [
            (
                "| setting | mode | direction | sv / sv1 | R^2 affine | R^2 cubic | R^2 cubic in (x, y) | counted, not"
                " affine |"
            ),
            "|---|---|---|---|---|---|---|---|",
        ],
    )
    for label in settings_run(data):
        runs = data[label].shapes or {}
        for mode in modes_run(data, label):
            per = [runs[run][mode]["directions"] for run in sorted(runs, key=int) if mode in runs[run]]
            if not per:
                continue
            summary = out.setdefault(label, {})[mode] = []
            for k in range(2, len(per[0])):
                med = {key: float(np.median([d[k][key] for d in per])) for key in per[0][k]}
                med["counted_not_affine"] = int(
                    sum(d[k]["sv_over_first"] > DIM_SHARE and d[k]["r2_affine"] < 0.5 for d in per)
                )
                summary.append(med)
                xy = f"{med['r2_cubic_xy']:.2f}" if "r2_cubic_xy" in med else ""
                lines.append(
                    f"| {label} | {mode} | {k + 1} | {med['sv_over_first']:.3f} | {med['r2_affine']:.2f} | "
                    f"{med['r2_cubic']:.2f} | {xy} | {med['counted_not_affine']} of {len(per)} |"
                )
    return out, lines


def split(data: StudyData, per_run: PerRun) -> tuple[dict, list[str]]:
    """Per setting and mode (medians over the runs): dim h, its part affine in p, the rest, dim p, the runs whose affine
    part has p's dimension, and the R^2 of h on an affine function of p and on a polynomial of degree shape.FAITHFUL."""
    out, lines = (
        {},
        [
            (
                "| setting | mode | dim h (count) | affine in p | the rest | dim p | runs with affine = dim p | "
                f"R^2 of h, affine in p | degree {shape.FAITHFUL} in p |"
            ),
            "|---|---|---|---|---|---|---|---|---|",
        ],
    )
    for label in settings_run(data):
        if not data[label].shapes:
            continue
        for mode in modes_run(data, label):
            v = {
                key: per_run(label, mode, key)
                for key in ("dim_h_count", "dim_h_affine", "dim_h_rest", "dim_p_count", "r2_h_affine", "r2_h_poly")
            }
            if not all(np.isfinite(list(v["dim_h_affine"].values()))):
                continue
            med = {key: float(np.median(list(x.values()))) for key, x in v.items()}
            same = sum(v["dim_h_affine"][r] == v["dim_p_count"][r] for r in v["dim_h_affine"])
            e = out.setdefault(label, {})[mode] = med | {"affine_is_dim_p": int(same)}
            lines.append(
                f"| {label} | {mode} | {e['dim_h_count']:.0f} | {e['dim_h_affine']:.0f} | {e['dim_h_rest']:.0f} |"
                f" {e['dim_p_count']:.0f} | {same} of {len(v['dim_h_affine'])} | {e['r2_h_affine']:.3f} |"
                f" {e['r2_h_poly']:.3f} |"
            )
    return out, lines


def wrap(data: StudyData, per_run: PerRun) -> tuple[dict, list[str]]:
    """Per setting whose first motor's ends meet, per mode (medians over the runs): h's gap between the ends over its
    median distance, D0 and D10 on the whole grid and away from the ends, and h's affine R^2 in p away from the ends."""
    out, lines = (
        {},
        [
            (
                "| setting | mode | gap between the ends | D0 | D0 away from the ends | D10 | D10 away from the ends | "
                "R^2 of h, affine in p, away from the ends |"
            ),
            "|---|---|---|---|---|---|---|---|",
        ],
    )
    for label in settings_run(data):
        runs = data[label].shapes or {}
        if not runs or not all("wrap_gap" in by_mode for by_mode in (runs[run][m] for run in runs for m in runs[run])):
            continue
        for mode in modes_run(data, label):
            med = {
                key: float(np.median(list(per_run(label, mode, key).values())))
                for key in ("wrap_gap", "D0", "D0_away", "D10", "D10_away", "r2_affine_away")
            }
            out.setdefault(label, {})[mode] = med
            lines.append(
                f"| {label} | {mode} | {med['wrap_gap']:.3f} | {med['D0']:.4f} | {med['D0_away']:.4f} | "
                f"{med['D10']:.4f} | {med['D10_away']:.4f} | {med['r2_affine_away']:.3f} |"
            )
    return out, lines


def height(data: StudyData) -> tuple[dict, list[str]]:
    """Per setting whose p is 3-D, per mode: how its median run's h holds the sensor's height (shape.height)."""
    out, lines = (
        {},
        [
            "| setting | mode | run | R^2 on (x, y) | R^2 on (x, y, z) | z's gain / x's and y's | z off the plane |",
            "|---|---|---|---|---|---|---|",
        ],
    )
    for label in settings_run(data):
        embedding = Path(data.folder) / label / "embedding_median.npz"
        if not embedding.exists() or len(data[label].runs[0].get("sv_p", [])) < 3:
            continue
        out[label] = shape.height(embedding, tuple(data[label].modes))
        for mode, e in out[label].items():
            lines.append(
                f"| {label} | {mode} | {e['run']} | {e['r2_xy']:.3f} | {e['r2_xyz']:.3f} | {e['z_gain_over_xy']:.2f} | "
                f"{e['z_off_plane']:.2f} |"
            )
    return out, lines


def named(name: str, data: StudyData, per_run: PerRun) -> tuple[dict, list[str]]:
    """One of the tables a study asks for by name (spec.TABLES)."""
    return {
        "changes": lambda: changes(data, per_run),
        "directions": lambda: directions(data),
        "split": lambda: split(data, per_run),
        "wrap": lambda: wrap(data, per_run),
        "height": lambda: height(data),
    }[name]()


INTRO = {
    "changes": (
        "Each setting's median paired change (runs paired by index: the setting minus the first setting) of D0 and "
        "D10 per mode ('same runs': the setting does not touch that mode, and its numbers are the first's):"
    ),
    "directions": (
        "What h's principal directions past the second hold, per run (medians over the runs): the direction's "
        "singular value over the first; the R^2 of its coordinate on an affine function of p (high: a direction of "
        f"space), on a polynomial of degree {shape.DEGREE} in p (high where the affine is low: the sheet of p's "
        "positions bends into it), and for a 3-D p on one in p's (x, y) alone (low: it needs the height); and in how "
        "many runs the direction counts in dim h (over a tenth of the first) with an affine R^2 under a half:"
    ),
    "split": (
        "h's dimensions split (per run, medians over the runs): h's part that an affine function of p gives (the"
        " directions of space it holds, at most p's dimension) and the rest (bends and anything else), each the count"
        " of its singular values over a tenth of h's first; and the R^2 of all of h on an affine function of p and on"
        f" a polynomial of degree {shape.FAITHFUL} (high where the affine is low: h a bent function of the sensor's"
        " position):"
    ),
    "wrap": (
        "The first motor's circle (its ends, -1 and +1, put the sensor at one place), per run, medians over the runs:"
        " h's distance between the grid's states that differ in that motor's end alone, over h's median distance"
        " between grid states (0: h closes the circle, as p does); and D0 and D10 on the whole grid and on its states"
        f" away from the ends (|m_1| <= {shape.AWAY:.2g}), with the R^2 of h on an affine function of p there:"
    ),
    "height": (
        "How each mode's median run (by D0) holds the height, for the settings whose p is 3-D: R^2 of h regressed on"
        " p's (x, y) and on (x, y, z); the height's gain in h (the norm of its column of the regression) over the mean"
        " of x's and y's; the share of that column off the plane of the x and y columns (0: the height folded into h's"
        " plane):"
    ),
}
