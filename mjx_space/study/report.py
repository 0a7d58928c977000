"""A study's report: report.md, report.json, tidy.csv and its figures (`study.figures`) in the study's folder, from its
analysis (`study.analysis`)."""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

from mjx_space import inference
from mjx_space.config import Config
from mjx_space.files import atomic_write
from mjx_space.results import strict
from mjx_space.study import figures, tables
from mjx_space.study.analysis import ESTIMATES, SCALES, Analysis, analyse
from mjx_space.study.spec import TABLES, Study

TREND_NOTE = (
    " A claim 'along AXIS' is Page's L test for ordered alternatives instead (`scipy.stats.page_trend_test`, one-sided,"
    " the runs as blocks and the axis's cells in its order): its p is Page's; its medians, runs its way and interval"
    " compare the axis's last cell with its first."
)


def _num(x: float | None, fmt: str = ".2g") -> str:
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, fmt)


def _interval(t: dict) -> str:
    """The Hodges-Lehmann estimate and 95% interval, as a ratio exp(.) for a log-ratio (a - b otherwise)."""
    if "hl" not in t:
        return "-"
    ratio = t["estimate"] == "log_ratio"
    f = (lambda v: _num(math.exp(v), ".3g")) if ratio else (lambda v: _num(v, ".3g"))
    tail = "" if ratio else " (a - b)"
    if not (math.isfinite(t["hl_low"]) and math.isfinite(t["hl_high"])):
        return f"{f(t['hl'])}{tail}, no 95% interval at {t['pairs']} pairs"
    return f"{f(t['hl'])} [{f(t['hl_low'])}, {f(t['hl_high'])}]{tail}"


def _row(t: dict, adjusted: bool) -> str:
    if t.get("missing"):
        return (
            f"| {t['label']} | {t['registration']} | - | - | - | - | - | - | - |"
            + (" - |" if adjusted else "")
            + f" {t['verdict']} |"
        )
    cells = [
        t["label"],
        t["registration"],
        str(t["n"]),
        _num(t["median_a"], ".4g"),
        _num(t["median_b"], ".4g"),
        _num(t["ratio"], ".3g"),
        f"{t['n_way']} of {t['pairs']}",
        _interval(t),
        _num(t["p"]),
    ]
    if adjusted:
        cells.append(_num(t.get("p_adjusted")))
    return "| " + " | ".join(cells + [t["verdict"]]) + " |"


def _sizes(settings: dict) -> list[str]:
    """The settings' sizes in words, and where they are below the paper's (a claim is about the size it ran at)."""
    paper = Config()
    sizes = {json.dumps(s["sizes"], sort_keys=True): s["sizes"] for s in settings.values() if "sizes" in s}
    if not sizes:
        return []
    words = [
        f"{z['n_runs']} runs of {z['n_rooms']} rooms x {z['n_transitions']:,} transitions, {z['n_epochs']} epochs"
        for z in sizes.values()
    ]
    out = [f"Sizes: {'; '.join(words)}{' (every setting)' if len(words) == 1 else ''}."]
    small = [k for z in sizes.values() for k in z if z[k] < getattr(paper, k)]
    if small:
        out[0] += (
            f" Below the paper's ({paper.n_runs} runs of {paper.n_rooms} rooms x {paper.n_transitions:,} transitions,"
            f" {paper.n_epochs} epochs) in {', '.join(dict.fromkeys(small))}: each verdict is about this size."
        )
    return [*out, ""]


def markdown(analysis: Analysis) -> str:
    """report.md."""
    res = analysis.report
    a = res["alpha"]
    lines = [f"# Study `{res['study']}`", ""]
    if res["description"]:
        lines += [res["description"].strip(), ""]
    reg = res["registration"]
    lines += [
        "Registration: "
        + (
            "none in this folder."
            if reg is None
            else f"first run at {reg['first_run_at']}, {len(reg['claims'])} claims."
        ),
        "",
        *_sizes(res["settings"]),
        "| setting | experiment | overrides | seed | runs | ran as (where the files differ from the entry) |",
        "|---|---|---|---|---|---|",
    ]
    for label, s in res["settings"].items():
        state = f"{s['runs_done']} of {s['runs_planned']}" + (
            "" if s["finished"] else " (unfinished)" if s["runs_done"] else " (not run)"
        )
        over = ", ".join(f"{k}: {v}" for k, v in s["overrides"].items()) or "-"
        ran = ", ".join(f"{k}: {v}" for k, v in s["ran_as"].items()) or "-"
        lines.append(f"| {label} | {s['experiment']} | {over} | {s['seed']} | {state} | {ran} |")
    head = (
        "| claim | registration | pairs | median a | median b | a / b | runs its way | Hodges-Lehmann a / b [95% CI]"
        " | p |"
    )
    lines += [
        "",
        f"## Registered claims: one family of {res['family_size']}, Holm-Bonferroni, shown at adjusted p < {a:g}",
        "",
        (
            "One-sided paired Wilcoxon signed-rank tests, ties dropped ('pairs': the non-tied ones; 'cannot be shown"
            f" at N pairs': 2^-N, the smallest p N pairs can give, is not under {a:g}, so the claim is not tested). The"
            " interval is the Hodges-Lehmann estimate of the paired ratio a / b (the exponential of the paired"
            " log-ratio's) with its 95% interval from the signed-rank distribution: the effect sizes the data leave"
            " possible." + (TREND_NOTE if any("cells" in t for t in res["claims"] + res["explore"]) else "")
        ),
        "",
        head + " Holm p | verdict |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    if res["family_size"]:
        tested = [t for t in res["claims"] if t.get("p") is not None]
        n = max(t["n"] for t in tested)
        reach = res["family_size"] * inference.smallest_p(n)
        said = f"a claim at {n} pairs can reach an adjusted p of {min(reach, 1):.2g} at best "
        said += f"({res['family_size']} x 2^-{n})"
        every = "every pair its way"
        if any("cells" in t for t in tested):  # Page's smallest p is not 2^-n
            every = "every pair its way, or every run's cells ranked in the axis's order"
            best = min(t["smallest_p"] for t in tested)
            reach = res["family_size"] * best
            said = (
                f"a claim can reach an adjusted p of {min(reach, 1):.2g} at best ({res['family_size']} x {best:.2g}, "
                "the smallest p of its test at its runs and cells)"
            )
        lines[-2:-2] = [
            f"In a family of {res['family_size']}, {said}: "
            + ("none can be shown at this count." if reach >= a else f"under {a:g} only with {every}."),
            "",
        ]
    lines += [_row(t, True) for t in res["claims"]] or ["| (none) |"]
    said = [t for t in res["claims"] + res["explore"] if t.get("text") or t.get("why")]
    if said:
        lines += ["", "What each claim says, as its entry gives it (and why its margin or bounds are that size):", ""]
        lines += [
            f"- {t['label']}: {t.get('text') or '-'}" + (f" (why: {t['why']})" if t.get("why") else "") for t in said
        ]
    lines += [
        "",
        "## Exploratory comparisons (raw p; never a verdict)",
        "",
        head + " |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    lines += [_row(t, False) for t in res["explore"]] or ["| (none) |"]
    tl = analysis.lines
    lines += ["", "## Medians per setting", "", *tl["medians"]]
    if tl["within_registered"]:
        lines += [
            "",
            "## The registered claims within each setting",
            "",
            (
                "Each cell: the verdict and Holm's adjusted p (**bold**: not shown at adjusted p < "
                f"{a:g}); the rows above give each one's medians, runs and interval:"
            ),
            "",
            *tl["within_registered"],
        ]
    if tl["within_explored"]:
        lines += [
            "",
            "## The exploratory comparisons within each setting",
            "",
            "Each cell: the raw one-sided p (two-sided for 'vs'); never a verdict:",
            "",
            *tl["within_explored"],
        ]
    for name in TABLES:
        if tl.get(name) and len(tl[name]) > 2:
            head = TABLES[name] if TABLES[name].startswith("h'") else TABLES[name][0].upper() + TABLES[name][1:]
            lines += ["", f"## {head}", "", tables.INTRO[name], "", *tl[name]]
    lines += [
        "",
        "## h's dimension at three thresholds, and without one",
        "",
        (
            "Medians over the runs: the count of h's centred singular values on the grid over 0.05, 0.1 and 0.2 of the"
            " first; the count (over 0.1 of the first) of the singular values of dh/dm averaged over the motor sample;"
            " TwoNN, MLE and local PCA on h over the motor sample; the linear probe's R^2 (p from h, held-out half of"
            " the grid); p's count at 0.1 and its TwoNN ('-': not recorded by that sweep's version):"
        ),
        "",
        "| setting | mode | 0.05 | 0.1 | 0.2 | dh/dm | TwoNN | MLE | lPCA | probe R^2 | p: count | p: TwoNN |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for label, s in res["settings"].items():
        for mode, c in s["dimension_counts"].items():
            est = " | ".join(_num(c.get(k), ".3g") for k in ESTIMATES[:5])
            lines.append(
                f"| {label} | {mode} | {c['0.05']:g} | {c['0.1']:g} | {c['0.2']:g} | {est} | {_num(c['p'], 'g')} | "
                f"{_num(c.get('id_twonn_p'), '.3g')} |"
            )
    versions = sorted({v for s in res["settings"].values() for v in s.get("skdim", [])})
    if versions:
        lines += ["", f"The estimators: scikit-dimension {', '.join(versions)} (recorded in shape.json)."]
    scaled = [
        (label, mode, c)
        for label, s in res["settings"].items()
        for mode, c in s["dimension_counts"].items()
        if any(k in c for k in SCALES)
    ]
    if scaled:
        lines += [
            "",
            "TwoNN over scales (exploratory; medians over the runs): h's and p's estimate with 1%, 25% and 50% of the"
            " largest ratios discarded (10% above), and at 10% on every 2nd and 4th point of the motor sample:",
            "",
            "| setting | mode | h: 1% | h: 25% | h: 50% | h: every 2nd | h: every 4th | p: 1% | p: 25% | p: 50% "
            "| p: every 2nd | p: every 4th |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        for label, mode, c in scaled:
            lines.append(f"| {label} | {mode} | " + " | ".join(_num(c.get(k), ".3g") for k in SCALES) + " |")
    return "\n".join(lines) + "\n"


def tidy_rows(study: Study, analysis: Analysis) -> list[dict]:
    """One row per setting, run and mode: the setting, its experiment, each key its entry overrides (a grid's cell
    values), the seed, the run, the mode and every scalar measure it has (recorded, and h's shape measures), for
    pandas or R as is."""
    keys = list(dict.fromkeys(k for s in study.settings.values() for k in s.overrides if k != "modes"))
    rows = []
    for label, s in study.settings.items():
        if label not in analysis.data.settings:
            continue
        d = analysis.data[label]
        for rec in sorted(d.runs, key=lambda r: (r["run"], r["mode"])):
            shape = (d.shapes or {}).get(str(rec["run"]), {}).get(rec["mode"], {})
            scalars = {
                k: v
                for k, v in {**rec, **shape}.items()
                if isinstance(v, (int, float)) and not isinstance(v, bool) and k != "run"
            }
            over = {k: s.overrides.get(k, "") for k in keys}
            rows.append(
                {"setting": label, "experiment": s.experiment, **over, "seed": s.seed, "run": rec["run"]}
                | {"mode": rec["mode"], **scalars}
            )
    return rows


def tidy_csv(rows: list[dict]) -> str:
    """The rows as CSV, every column any row has (empty where a row lacks it), lists and mappings as JSON."""
    columns = list(dict.fromkeys(k for r in rows for k in r))
    out = io.StringIO()
    writer = csv.DictWriter(out, columns, restval="", lineterminator="\n")
    writer.writeheader()
    for r in rows:
        writer.writerow({k: json.dumps(v) if isinstance(v, (list, dict)) else v for k, v in r.items()})
    return out.getvalue()


def write(study: Study, folder: Path) -> dict:
    """Analyse the study's folder and write report.md, report.json and its figures there; report.json's content."""
    folder = Path(folder)
    analysis = analyse(study, folder)
    folder.mkdir(parents=True, exist_ok=True)
    atomic_write(folder / "report.json", json.dumps(strict(analysis.report), indent=1, allow_nan=False) + "\n")
    atomic_write(folder / "report.md", markdown(analysis))
    atomic_write(folder / "tidy.csv", tidy_csv(tidy_rows(study, analysis)))
    figures.claims_figure(analysis.report, folder / "study.png")
    figures.runs_figure(
        analysis.data,
        study.figure,
        analysis.per_run,
        folder / "runs.png",
        f"{study.name}: every run (dots; a run's values joined across the settings), medians as bars",
    )
    figures.path_figure(study, folder, analysis.data)
    return analysis.report
