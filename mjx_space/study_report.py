"""A study's report from its files alone: report.md, report.json and study.png in the study's folder.

Each setting's runs come from its results.json (finished) or its checkpoints' runs.json (unfinished, said so); the shape
measures from its shape.json (or its embeddings). The registered claims are one family, corrected with Holm; a claim not
registered before the first run, and every `explore:` entry, is exploratory: its raw p is printed, never a verdict.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from mjx_space import inference, shape, study_tables
from mjx_space.results import dimension_count, strict
from mjx_space.studies import COUNT_AT, PAIR, TABLES, Claim, Study, read_registration, registration_status

THRESHOLDS = (0.05, 0.1, 0.2)  # the count of h's singular values over each share of the first, side by side
ESTIMATES = (
    "dim_jac_count",
    "id_twonn_h",
    "id_mle_h",
    "id_lpca_h",
    "probe_r2",
    "id_twonn_p",
)  # beside the counts, where recorded
UNFINISHED = "unfinished_runs.json"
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


def setting_runs(folder: Path) -> tuple[list[dict], bool]:
    """A setting's run records and whether it is finished (results.json), from its checkpoints or as published
    otherwise.
    """
    if (folder / "results.json").exists():
        return json.loads((folder / "results.json").read_text())["runs"], True
    from mjx_space.checkpoints import finished_runs  # orbax's import only where a report reads checkpoints

    if (folder / "checkpoints").is_dir() and (runs := finished_runs(folder / "checkpoints")):
        return runs, False
    if (folder / UNFINISHED).exists():
        return json.loads((folder / UNFINISHED).read_text()), False
    return [], False


def value(rec: dict, measure: str, shapes: dict | None) -> float:
    """One run and mode's value of a measure: recorded, derived, a count at a threshold or a shape measure (NaN if
    absent).
    """
    if measure in rec and isinstance(rec[measure], (int, float)):
        return float(rec[measure])
    if measure in ("sv3_sv2", "sv3_sv2_p"):
        sv = rec["sv_p" if measure.endswith("_p") else "sv_h"]
        return sv[2] / sv[1] if len(sv) > 2 else 0.0
    if m := COUNT_AT.match(measure):
        return float(dimension_count(rec[f"sv_{m[1]}"], float(m[2])))
    if measure in shape.MEASURES and shapes is not None:
        got = shapes.get(str(rec["run"]), {}).get(rec["mode"], {})
        return float(got[measure]) if measure in got else float("nan")
    return float("nan")


def side_values(data: dict, side: tuple[str, str], measure: str) -> dict[int, float]:
    """{run: value} of one (setting, mode); for a pair measure (NAME@OTHER), each run's h against the same run's in
    OTHER.
    """
    label, mode = side
    runs, shapes = data[label]["runs"], data[label]["shapes"]
    if pair := PAIR.match(measure):
        found = data[label]["pairs"].get(pair[2])
        if found is None:
            found = data[label]["pairs"][pair[2]] = (
                shape.of_pair(data["_folder"], label, pair[2], data["_modes"][label]) or {}
            )
        return {int(run): v[mode][pair[1]] for run, v in found.items() if mode in v and pair[1] in v[mode]}
    return {r["run"]: value(r, measure, shapes) for r in runs if r["mode"] == mode}


def test_claim(data: dict, c: Claim) -> dict:
    """A claim's paired test over the runs both sides have (NaN values dropped), with its label and what it says."""
    a, b = side_values(data, c.a, c.measure), side_values(data, c.b, c.measure)
    runs = sorted(r for r in set(a) & set(b) if np.isfinite(a[r]) and np.isfinite(b[r]))
    out = {"label": c.label, **c.as_dict(), "runs": runs}
    if len(runs) < 1:
        return out | {"pairs": 0, "n": 0, "p": None, "testable": False, "smallest_p": 1.0, "missing": True}
    return out | inference.paired_test(
        np.array([a[r] for r in runs]), np.array([b[r] for r in runs]), c.direction, c.margin
    )


def load_data(study: Study, folder: Path) -> dict:
    """Every setting's runs, whether it is finished, and its shape measures (from its files, computed once and kept)."""
    data = {}
    for label in study.settings:
        runs, done = setting_runs(folder / label)
        shapes = shape.of_sweep(folder / label, study.config(label).modes) if runs else None
        data[label] = {
            "runs": runs,
            "finished": done,
            "n_runs": len({r["run"] for r in runs}),
            "shapes": shapes,
            "pairs": {},
        }
    data["_folder"], data["_modes"] = folder, {label: study.config(label).modes for label in study.settings}
    return data


def ran_as(study: Study, folder: Path, label: str) -> dict:
    """The keys whose recorded value (the setting's results.json in today's keys) differs from the entry's config."""
    from mjx_space.config import make_config, upgrade_recorded

    path = folder / label / "results.json"
    if not path.exists():
        return {}
    recorded = make_config(upgrade_recorded(json.loads(path.read_text())["config"])).to_dict()
    want = study.config(label).to_dict()
    return {k: recorded[k] for k in want if recorded.get(k) != want[k] and not (k == "precision" and want[k] == "auto")}


def analyse(study: Study, folder: Path) -> dict:
    """report.json's content: per setting its state and counts, the family's tests and the exploratory ones."""
    folder = Path(folder)
    reg = read_registration(folder)
    data = load_data(study, folder)
    confirm, explore = [], []
    for c in study.claims:
        registered, status = registration_status(c, reg)
        t = test_claim(data, c) | {"registration": status}
        (confirm if registered else explore).append(t)
    explore += [test_claim(data, c) | {"registration": "exploratory: an explore: entry"} for c in study.explore]
    complete = [t for t in confirm if not t.get("missing")]
    corrected = inference.correct(complete)

    def absent(t: dict) -> str:
        ran = all(data[side.split("/")[0]]["runs"] for side in (t["a"], t["b"]))
        return "no value of this measure on both sides" if ran else "not run yet"

    confirm = corrected + [t | {"verdict": absent(t)} for t in confirm if t.get("missing")]
    for t in explore:
        t["verdict"] = "exploratory" if not t.get("missing") else absent(t)
        t["p_adjusted"] = None
        if t.get("testable") is False and not t.get("missing"):
            t["verdict"] = f"exploratory; cannot be shown at {t['n']} pairs"
    settings = {}
    for label in study.settings:
        d, s = data[label], study.settings[label]
        entry = {
            "experiment": s.experiment,
            "overrides": s.overrides,
            "seed": s.seed,
            "runs_planned": s.runs,
            "runs_done": d["n_runs"],
            "finished": d["finished"],
            "ran_as": ran_as(study, folder, label),
            "dimension_counts": {},
        }
        for mode in study.config(label).modes:
            recs = [r for r in d["runs"] if r["mode"] == mode and "sv_h" in r]
            if recs:
                entry["dimension_counts"][mode] = {
                    f"{t:g}": float(np.median([dimension_count(r["sv_h"], t) for r in recs])) for t in THRESHOLDS
                }
                entry["dimension_counts"][mode]["p"] = (
                    float(np.median([dimension_count(r["sv_p"], 0.1) for r in recs]))
                    if all("sv_p" in r for r in recs)
                    else None
                )
                entry["dimension_counts"][mode]["runs_each"] = {
                    f"{t:g}": [dimension_count(r["sv_h"], t) for r in recs] for t in THRESHOLDS
                }
                for key in ESTIMATES:
                    v = [value(r, key, d["shapes"]) for r in recs]
                    if all(np.isfinite(v)):
                        entry["dimension_counts"][mode][key] = float(np.median(v))
        settings[label] = entry

    def per_run(label: str, mode: str, measure: str) -> dict[int, float]:
        pair = PAIR.match(measure)
        return {} if pair and pair[2] == label else side_values(data, (label, mode), measure)

    tables = {
        "medians": study_tables.medians(data),
        "within_registered": study_tables.within(confirm, True, list(study.settings)),
        "within_explored": study_tables.within(explore, False, list(study.settings)),
    }
    tables |= {name: study_tables.named(name, data, per_run) for name in study.tables}
    out = {
        "study": study.name,
        "description": study.description,
        "alpha": inference.ALPHA,
        "level": inference.LEVEL,
        "registration": reg,
        "settings": settings,
        "claims": confirm,
        "explore": explore,
        "family_size": sum(t.get("p") is not None for t in confirm),
        "tables": {name: found for name, (found, _) in tables.items()},
    }
    out["_lines"] = {name: lines for name, (_, lines) in tables.items()}
    out["_per_run"], out["_data"] = per_run, data
    return out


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


def markdown(res: dict) -> str:
    """report.md."""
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
            " possible."
        ),
        "",
        head + " Holm p | verdict |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    if res["family_size"]:
        n = max(t["n"] for t in res["claims"] if t.get("p") is not None)
        reach = res["family_size"] * inference.smallest_p(n)
        lines[-2:-2] = [
            f"In a family of {res['family_size']}, a claim at {n} pairs can reach an adjusted p of "
            f"{min(reach, 1):.2g} at best ({res['family_size']} x 2^-{n}): "
            + ("none can be shown at this count." if reach >= a else f"under {a:g} only with every pair its way."),
            "",
        ]
    lines += [_row(t, True) for t in res["claims"]] or ["| (none) |"]
    lines += [
        "",
        "## Exploratory comparisons (raw p; never a verdict)",
        "",
        head + " |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    lines += [_row(t, False) for t in res["explore"]] or ["| (none) |"]
    tl = res["_lines"]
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
            lines += ["", f"## {head}", "", study_tables.INTRO[name], "", *tl[name]]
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
    return "\n".join(lines) + "\n"


def figure(res: dict, path: Path) -> None:
    """study.png: every claim's Hodges-Lehmann ratio with its 95% interval (log scale), the null's line, the verdict."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mjx_space.plots import _save

    rows = [t for t in res["claims"] + res["explore"] if "hl" in t and t["estimate"] == "log_ratio"]
    fig, ax = plt.subplots(figsize=(9, 0.32 * max(len(rows), 4) + 1.2), constrained_layout=True)
    colour = {"shown": "tab:green", "not shown": "tab:red"}
    for i, t in enumerate(rows):
        y = len(rows) - 1 - i
        lo, hi = (math.exp(v) if math.isfinite(v) else None for v in (t["hl_low"], t["hl_high"]))
        c = colour.get(t["verdict"], "0.55")
        ax.plot([lo or 1e-3, hi or 1e3], [y, y], color=c, lw=2, solid_capstyle="butt")
        ax.plot(math.exp(t["hl"]), y, "o", color=c, ms=5)
        null = t["margin"] if t["direction"] == "at_most" else 1.0
        ax.plot([null, null], [y - 0.4, y + 0.4], color="k", lw=1)
    n_confirm = sum(t in res["claims"] for t in rows)
    if 0 < n_confirm < len(rows):
        ax.axhline(len(rows) - n_confirm - 0.5, color="0.3", ls="--", lw=0.8)
        ax.text(
            0.99,
            len(rows) - n_confirm - 0.35,
            "registered above, exploratory below",
            ha="right",
            va="bottom",
            fontsize=7,
            color="0.3",
            transform=ax.get_yaxis_transform(),
        )
    ax.set_yticks(range(len(rows)), [t["label"] for t in reversed(rows)], fontsize=7)
    from matplotlib.ticker import FixedLocator, FuncFormatter, LogLocator, NullFormatter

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
    ax.set_title(
        f"{res['study']}: green shown, red not shown (Holm, p < {res['alpha']:g}), grey exploratory or not testable",
        fontsize=9,
    )
    ax.grid(axis="x", alpha=0.3, which="both")
    _save(fig, path)


def write(study: Study, folder: Path) -> dict:
    """Analyse the study's folder and write report.md, report.json and study.png there."""
    from mjx_space.files import atomic_write

    folder = Path(folder)
    res = analyse(study, folder)
    folder.mkdir(parents=True, exist_ok=True)
    plain = {k: v for k, v in res.items() if not k.startswith("_")}
    atomic_write(folder / "report.json", json.dumps(strict(plain), indent=1, allow_nan=False) + "\n")
    atomic_write(folder / "report.md", markdown(res))
    figure(res, folder / "study.png")
    study_tables.runs_figure(
        res["_data"],
        study.figure,
        res["_per_run"],
        folder / "runs.png",
        f"{study.name}: every run (dots; a run's values joined across the settings), medians as bars",
    )
    path_figure(study, folder, res["_data"])
    return plain


def path_figure(study: Study, folder: Path, data: dict) -> None:
    """path.png: h through the switch of worlds in every setting whose schedule left run 0's path
    (`plots.lifetime_figure`).
    """
    import numpy as np

    from mjx_space.plots import PATH_FILE, _save, lifetime_figure

    settings = {}
    for label in study.settings:
        file, runs = folder / label / PATH_FILE, data[label]["runs"]
        if file.is_file() and runs and "path_D0" in runs[0]:
            with np.load(file) as z:
                settings[label] = (runs, dict(z))
    if settings and all(int(s[1]["switch"]) >= 0 for s in settings.values()):
        _save(lifetime_figure(settings, study.config(next(iter(settings))).modes[0]), folder / "path.png")
