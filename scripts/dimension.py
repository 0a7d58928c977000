"""The dimension study: does h take the dimension of the sensor's space when the sensor moves in 3-D?

    python scripts/dimension.py [--out docs/dimension] [--only NAME ...]   # runs what is unfinished, then reports
    python scripts/dimension.py --report-only
    python scripts/dimension.py --out ~/dimension_study --publish docs/dimension   # a study run elsewhere, into the docs

Every `dim_*` experiment of the package's experiments file is one setting (a body, dim_h 3 or 5, full
size, 10 runs, float32). Each is a sweep into OUT/<name>/ (results.json, results.csv, the figures);
a finished one is skipped, an unfinished one resumes from its checkpoints. The report (OUT/table.md,
OUT/dimension.json, OUT/settings.png) pairs the runs of a 3-D setting with the planar one of the same dim_h (same seed,
same motor draws): the third centred singular value of nominal's h over its second, the estimated
dimensions (the count of singular values over a tenth of the first, the participation ratio), and the
paper's orderings per setting, each a one-sided paired Wilcoxon test at p < 0.01; and, from every run's
embedding (OUT/<name>/directions.json), what each of h's principal directions past the second holds: a
direction of space (affine in p), a bend of the positions' sheet (cubic in p, not affine) or neither, and
whether h closes the first motor's circle; and it pairs each flying setting with the lift's, each *_arc one with
the full turn's.
`--publish DOCS` copies each finished setting's results, figures and directions into DOCS/<name>/, an unfinished
one's finished runs (its checkpoints' runs.json) as DOCS/<name>/unfinished_runs.json, and writes the report there
from those files alone.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

import numpy as np
from scipy.stats import wilcoxon

from mjx_space.config import MODES, load_config, load_experiments, make_config, upgrade_recorded
from mjx_space.devices import use_cpu_cores
from mjx_space.results import DIM_SHARE
from mjx_space.shape import AWAY, DEGREE, FAITHFUL, directions, r2, split, wrap
from mjx_space.stats import ALPHA, claim_tests, format_tests

PREFIX = "dim_"
UNFINISHED = "unfinished_runs.json"
DIRECTIONS = "directions.json"
PUBLISHED = ("results.json", "results.csv", "embedding_median.npz", "*.png")  # and DIRECTIONS, from every run's embedding


def settings() -> list[str]:
    """The study's experiments, in the file's order."""
    return [name for name in load_experiments() if name.startswith(PREFIX)]


def finished(out: Path, name: str) -> dict | None:
    """A finished sweep's results if its config is today's experiment's."""
    path = out / name / "results.json"
    if not path.exists():
        return None
    res = json.loads(path.read_text())
    recorded = make_config(upgrade_recorded(res["config"])).to_dict()  # keys added since: the values they had then
    return res if recorded == load_config(name).to_dict() else None


def run(out: Path, name: str, seed: int = 0) -> dict:
    """Run (or resume) one setting's sweep."""
    from mjx_space.loop import run_sweep

    folder = out / name
    resume = (folder / "checkpoints" / "meta.json").exists() and not (folder / "results.json").exists()
    print(f"{name}: {'resuming' if resume else 'running'} into {folder}", file=sys.stderr, flush=True)
    return run_sweep(load_config(name), folder, name, seed=seed, resume=resume, progress=True,
                     log=lambda line: print(line, file=sys.stderr))


def per_run(res: dict, mode: str, key) -> dict[int, float]:
    """{run: value} of one mode, value = key(record)."""
    return {r["run"]: float(key(r)) for r in res["runs"] if r["mode"] == mode}


def third_over_second(rec: dict, of: str = "sv_h") -> float:
    """h's (or with of="sv_p", p's) third centred singular value over its second (0 for two dimensions)."""
    sv = rec[of]
    return sv[2] / sv[1] if len(sv) > 2 else 0.0


def paired(a: dict[int, float], b: dict[int, float]) -> dict:
    """One-sided paired Wilcoxon test of a > b over the runs both have: medians, their ratio, p, the runs a's way."""
    runs = sorted(set(a) & set(b))
    x, y = np.array([a[r] for r in runs]), np.array([b[r] for r in runs])
    p = float(wilcoxon(x, y, alternative="greater").pvalue) if len(runs) > 1 and np.any(x != y) else 1.0
    ma, mb = float(np.median(x)), float(np.median(y))
    return {"n": len(runs), "median_a": ma, "median_b": mb, "ratio": ma / mb if mb else float("inf"), "p": p,
            "n_way": int(np.sum(x > y)), "shown": p < ALPHA}


def paired_row(cells: list, t: dict, digits: int) -> str:
    """One row of a paired table: the cells naming it, then the test's medians (to digits), ratio, runs, p and verdict."""
    return (f"| {' | '.join(map(str, cells))} | {t['median_a']:.{digits}f} | {t['median_b']:.{digits}f} | {t['ratio']:.2f} | "
            f"{t['n_way']} of {t['n']} | {t['p']:.2g} | {'yes' if t['shown'] else 'not shown'} |")


def against(rows: dict[str, dict], pairs: list[tuple[str, str]], measures: list[tuple]) -> tuple[dict, list[str]]:
    """Each (setting, other) pair per mode and measure (label, key, whether the setting's is the higher, digits): the paired
    test of the higher side's over the other's, as {"high > low: mode label": test} and the table's rows."""
    out, lines = {}, []
    for name, other in pairs:
        for mode in MODES:
            for label, key, mine_higher, digits in measures:
                high, low = (name, other) if mine_higher else (other, name)
                t = out[f"{high} > {low}: {mode} {label}"] = paired(per_run(rows[high], mode, key), per_run(rows[low], mode, key))
                lines.append(paired_row([high, low, mode, label], t, digits))
    return out, lines


def unfinished_runs(folder: Path) -> list[dict]:
    """An unfinished sweep's finished runs: from its checkpoints, or as published (empty if none)."""
    for path in (folder / "checkpoints" / "runs.json", folder / UNFINISHED):
        if path.exists():
            return json.loads(path.read_text())
    return []


def run_directions(folder: Path) -> dict[str, dict[str, dict]] | None:
    """{run: {mode: {"directions": directions(h, p), **split(h, p), **wrap(h, p, m)}}} of a finished setting: as
    published, or from its checkpoints' embeddings."""
    if (folder / DIRECTIONS).exists():
        return json.loads((folder / DIRECTIONS).read_text())
    files = sorted((folder / "checkpoints" / "embeddings").glob("run_*.npz"), key=lambda f: int(f.stem[4:]))
    if not files:
        return None
    out = {}
    for f in files:
        with np.load(f) as z:
            p, m = z["p"].astype(np.float64), z["m"].astype(np.float64)
            out[f.stem[4:]] = {mode: {"directions": directions(h, p), **split(h, p), **wrap(h, p, m)}
                               for mode in MODES if mode in z.files for h in [z[mode].astype(np.float64)]}
    return out


def publish(out: Path, docs: Path) -> dict:
    """Copy what the study in OUT has made into DOCS (results and figures, or an unfinished setting's runs), then report there."""
    for name in settings():
        src, dst = out / name, docs / name
        done = (src / "results.json").exists()
        runs = [] if done else unfinished_runs(src)
        if not done and not runs:
            continue
        if dst.exists():
            shutil.rmtree(dst)
        dst.mkdir(parents=True)
        if runs:
            (dst / UNFINISHED).write_text(json.dumps(runs) + "\n")
            continue
        for pattern in PUBLISHED:
            for f in src.glob(pattern):
                shutil.copy2(f, dst / f.name)
        found = run_directions(src)
        if found is not None:
            (dst / DIRECTIONS).write_text(json.dumps(found) + "\n")
    return report(docs)


def figure(rows: dict[str, dict], path: Path) -> None:
    """settings.png: per setting, each run's third singular value of h over its second and h's estimated dimension, against p's."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mjx_space.plots import COLOURS, _save

    fig, axes = plt.subplots(3, 2, figsize=(10, 8.6), constrained_layout=True)
    for col, suffix in enumerate(("", "_h5")):
        bodies = [name.removesuffix(suffix) for name in settings() if name.endswith("_h5") == bool(suffix)]
        for row, (label, key) in enumerate((("sv3 / sv2", third_over_second), ("dimension (count)", lambda r: r["dim_h_count"]),
                                            ("affine in p (count)", lambda r: r["dim_h_affine"]))):
            ax = axes[row, col]
            for i, body in enumerate(bodies):
                res = rows.get(body + suffix)
                if res is None or (row == 2 and "dim_h_affine" not in res["runs"][0]):
                    ax.text(i, 0.5, "not run\nyet" if res is None else "not\nfinished", ha="center", va="center", transform=ax.get_xaxis_transform(), color="0.5", fontsize=8)
                    continue
                for j, mode in enumerate(MODES):
                    y = np.array(list(per_run(res, mode, key).values()))
                    x = i + 0.22 * (j - 1) + np.linspace(-0.05, 0.05, len(y))
                    ax.scatter(x, y, s=12, color=COLOURS.get(mode, "k"), label=mode if i == 0 else None, zorder=3)
                    ax.hlines(np.median(y), x.min() - 0.04, x.max() + 0.04, color=COLOURS.get(mode, "k"), lw=1.5, zorder=2)
                p_key = (lambda r: third_over_second(r, "sv_p")) if row == 0 else (lambda r: r["dim_p_count"])
                ax.hlines(np.median(list(per_run(res, MODES[0], p_key).values())), i - 0.4, i + 0.4, color="k", ls="--", lw=1,
                          label="p" if i == 0 else None, zorder=1)
            ticks = [b.removeprefix(PREFIX) + (f"\n{len({r['run'] for r in rows[b + suffix]['runs']})} runs" if b + suffix in rows else "")
                     for b in bodies]
            ax.set_xticks(range(len(bodies)), ticks)
            ax.set_xlim(-0.6, len(bodies) - 0.4)
            ax.set_ylabel(label)
            title = ("third singular value of h over its second", "estimated dimension of h",
                     "h's dimensions an affine function of p gives")[row]
            ax.set_title(f"dim_h {5 if suffix else 3}: {title}", fontsize=9)
            ax.grid(axis="y", alpha=0.3)
    for ax in axes[1:].ravel():
        ax.set_ylim(0.5, 5.5)
    fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="outside right upper", fontsize=8)
    fig.suptitle("h on the evaluation grid, each run a dot, medians as bars; p's median dashed", fontsize=10)
    _save(fig, path)


def height_in_h(embedding: Path) -> dict[str, dict]:
    """Per mode, how the median run's h holds the sensor's height: h regressed on p's (x, y) and on (x, y, z), and the
    share of the height's direction in h (its column of the regression) that leaves the plane of the x and y columns."""
    out = {}
    with np.load(embedding) as z:
        p = z["p"].astype(np.float64) - z["p"].mean(0)
        for mode in MODES:
            if mode not in z.files:
                continue
            h = z[mode].astype(np.float64) - z[mode].mean(0)
            a = np.linalg.lstsq(p, h, rcond=None)[0]
            a_xy, a_z = a[:2].T, a[2]
            off = a_z - a_xy @ np.linalg.lstsq(a_xy, a_z, rcond=None)[0]
            out[mode] = {"run": int(z[f"run_{mode}"]), "r2_xy": r2(p[:, :2], h), "r2_xyz": r2(p, h),
                         "z_gain_over_xy": float(np.linalg.norm(a_z) / np.linalg.norm(a_xy, axis=0).mean()),
                         "z_off_plane": float(np.linalg.norm(off) / np.linalg.norm(a_z))}
    return out


def report(out: Path) -> dict:
    """The study's table (OUT/table.md), numbers (OUT/dimension.json) and figure (OUT/settings.png) from the finished settings, and from an unfinished
    one's checkpoints the runs it has finished (said so)."""
    rows, partial = {}, []
    for name in settings():
        path, unfinished = out / name / "results.json", unfinished_runs(out / name)
        if path.exists():
            rows[name] = json.loads(path.read_text())
        elif unfinished:
            rows[name] = {"runs": unfinished}
            partial.append(name)
    found = {name: run_directions(out / name) for name in rows if name not in partial}
    found = {name: runs for name, runs in found.items() if runs}
    for name, runs in found.items():
        for r in rows[name]["runs"]:
            r.update({key: runs[str(r["run"])][r["mode"]][key] for key in ("dim_h_affine", "dim_h_rest", "r2_h_affine", "r2_h_poly")})
    out_json, lines = {"settings": {}, "third_dimension": {}}, []
    lines.append("| setting | runs | mode | D0 | D10 | sv3 / sv2 of h | dim h (count, PR) | dim p (count, PR) | runs with dim h = dim p (count) |")
    lines.append("|---|---|---|---|---|---|---|---|---|")
    for name, res in rows.items():
        n = len({r["run"] for r in res["runs"]})
        entry = {}
        for mode in MODES:
            med = lambda key: float(np.median(list(per_run(res, mode, key).values())))
            entry[mode] = {"D0": med(lambda r: r["D0"]), "D10": med(lambda r: r["D10"]), "sv3_sv2": med(third_over_second),
                           "dim_h_count": med(lambda r: r["dim_h_count"]), "dim_h_pr": med(lambda r: r["dim_h_pr"]),
                           "dim_p_count": med(lambda r: r["dim_p_count"]), "dim_p_pr": med(lambda r: r["dim_p_pr"])}
            e = entry[mode]
            e["dim_h_is_dim_p"] = sum(r["dim_h_count"] == r["dim_p_count"] for r in res["runs"] if r["mode"] == mode)
            lines.append(f"| {name} | {n} | {mode} | {e['D0']:.4f} | {e['D10']:.4f} | {e['sv3_sv2']:.3f} | "
                         f"{e['dim_h_count']:.0f}, {e['dim_h_pr']:.2f} | {e['dim_p_count']:.0f}, {e['dim_p_pr']:.2f} | "
                         f"{e['dim_h_is_dim_p']} of {n} |")
        out_json["settings"][name] = {"runs": n, "medians": entry, "claims": claim_tests(res["runs"])}
    missing = [name for name in settings() if name not in rows]
    if partial:
        lines += ["", f"Unfinished, the runs it has finished so far only (its checkpoints' runs.json, published as "
                  f"NAME/{UNFINISHED}): {', '.join(partial)}."]
    if missing:
        lines += ["", f"Not run yet: {', '.join(missing)}."]
    lines += ["", "Nominal's h against the planar body's of the same dim_h, paired by run (one-sided Wilcoxon, p < 0.01):", "",
              "| setting | against | runs | measure | median | planar's | ratio | runs its way | p | shown |", "|---|---|---|---|---|---|---|---|---|---|"]
    for name, res in rows.items():
        base = "dim_planar_h5" if name.endswith("_h5") else "dim_planar"
        if name == base or base not in rows:
            continue
        for label, key in (("sv3 / sv2", third_over_second), ("dim h (count)", lambda r: r["dim_h_count"]),
                           ("dim h (PR)", lambda r: r["dim_h_pr"]), ("dim h (affine in p)", lambda r: r["dim_h_affine"])):
            if label == "dim h (affine in p)" and not {name, base} <= set(found):
                continue
            t = paired(per_run(res, "nominal", key), per_run(rows[base], "nominal", key))
            out_json["third_dimension"][f"{name} > {base}: {label}"] = t
            lines.append(paired_row([name, base, t["n"], label], t, 3))
    lines += ["", "Each dim_h 5 setting against its dim_h 3 one (same seed, same data), D higher with dim_h 5, paired by run "
              "(one-sided Wilcoxon, p < 0.01; not one of the study's claims: a look whose direction was taken from dim_planar_h5, "
              "the first setting with dim_h 5 to finish):", "",
              "| setting | against | mode | measure | median | dim_h 3's | ratio | runs its way | p | shown |", "|---|---|---|---|---|---|---|---|---|---|"]
    out_json["dim_h"] = {}
    for name, res in rows.items():
        base = name.removesuffix("_h5")
        if name == base or base not in rows:
            continue
        for mode in MODES:
            for measure in ("D0", "D10"):
                t = paired(per_run(res, mode, lambda r: r[measure]), per_run(rows[base], mode, lambda r: r[measure]))
                out_json["dim_h"][f"{name} > {base}: {mode} {measure}"] = t
                lines.append(paired_row([name, base, mode, measure], t, 4))
    header = ["| setting | against | mode | measure, higher in the setting | median | the other's | ratio | runs its way | p | shown |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    d0, d10 = ("D0", lambda r: r["D0"], False, 4), ("D10", lambda r: r["D10"], False, 4)
    pairs = [(name, name.removesuffix("_arc")) for name in rows if name.endswith("_arc")]
    pairs = [(a, b) for a, b in pairs if b in rows and not {a, b} & set(partial)]
    r2 = [("r2_h_affine", lambda r: r["r2_h_affine"], True, 3)] if all({a, b} <= set(found) for a, b in pairs) else []
    out_json["arc"], arc_lines = against(rows, pairs, [d0, d10, *r2])
    if arc_lines:
        lines += ["", "Each *_arc setting against the one without the suffix (same seed, the same motor draws; its first motor stops short "
                  "of a full turn, so there is no circle for h to close), paired by run (one-sided Wilcoxon, p < 0.01, of the first "
                  "column's setting higher; the prediction, written before dim_vertical_arc ran: without the circle D is lower and h "
                  "closer to affine in p):", "", *header, *arc_lines]
    pairs = [(name, name.replace("flying", "lift")) for name in rows if "flying" in name]
    pairs = [(a, b) for a, b in pairs if b in rows and not {a, b} & set(partial)]
    out_json["flying"], fly_lines = against(rows, pairs, [("sv3 / sv2", third_over_second, True, 3), d0, d10])
    if fly_lines:
        lines += ["", "Each dim_flying setting against the lift's of the same dim_h (the same body and seed; the base also hops "
                  "vertically, static's excepted, which stays on the floor and so is the same run), paired by run (one-sided "
                  "Wilcoxon, p < 0.01, of the first column's setting higher; the question put before dim_flying ran: does the "
                  "base's vertical hop give nominal's h the height, sv3 / sv2 higher and D lower with it?):", "", *header, *fly_lines]
    lines += ["", "How each mode's median run (by D0) holds the height, for the settings whose p is 3-D: R^2 of h regressed on p's "
              "(x, y) and on (x, y, z); the height's gain in h (the norm of its column of the regression) over the mean of x's "
              "and y's; the share of that column off the plane of the x and y columns (0: the height folded into h's plane):", "",
              "| setting | mode | run | R^2 on (x, y) | R^2 on (x, y, z) | z's gain / x's and y's | z off the plane |",
              "|---|---|---|---|---|---|---|"]
    out_json["height"] = {}
    for name, res in rows.items():
        embedding = out / name / "embedding_median.npz"
        if not embedding.exists() or len(res["runs"][0]["sv_p"]) < 3:
            continue
        out_json["height"][name] = height_in_h(embedding)
        for mode, e in out_json["height"][name].items():
            lines.append(f"| {name} | {mode} | {e['run']} | {e['r2_xy']:.3f} | {e['r2_xyz']:.3f} | {e['z_gain_over_xy']:.2f} | "
                         f"{e['z_off_plane']:.2f} |")
    lines += ["", "What h's principal directions past the second hold, per run (medians over the runs): the direction's singular "
              "value over the first; the R^2 of its coordinate on an affine function of p (high: a direction of space), on a "
              f"polynomial of degree {DEGREE} in p (high where the affine is low: the sheet of p's positions bends into it), and for "
              "a 3-D p on one in p's (x, y) alone (low: it needs the height); and in how many runs the direction counts in dim h "
              "(over a tenth of the first) with an affine R^2 under a half:", "",
              "| setting | mode | direction | sv / sv1 | R^2 affine | R^2 cubic | R^2 cubic in (x, y) | counted, not affine |",
              "|---|---|---|---|---|---|---|---|"]
    out_json["directions"] = {}
    for name, runs in found.items():
        summary = out_json["directions"][name] = {}
        for mode in MODES:
            per = [runs[run][mode]["directions"] for run in sorted(runs, key=int) if mode in runs[run]]
            summary[mode] = []
            for k in range(2, len(per[0])):
                med = {key: float(np.median([d[k][key] for d in per])) for key in per[0][k]}
                med["counted_not_affine"] = int(sum(d[k]["sv_over_first"] > DIM_SHARE and d[k]["r2_affine"] < 0.5 for d in per))
                summary[mode].append(med)
                xy = f"{med['r2_cubic_xy']:.2f}" if "r2_cubic_xy" in med else ""
                lines.append(f"| {name} | {mode} | {k + 1} | {med['sv_over_first']:.3f} | {med['r2_affine']:.2f} | "
                             f"{med['r2_cubic']:.2f} | {xy} | {med['counted_not_affine']} of {len(per)} |")
    lines += ["", "h's dimensions split (per run, medians over the runs): h's part that an affine function of p gives (the directions "
              "of space it holds, at most p's dimension) and the rest (bends and anything else), each the count of its singular "
              f"values over a tenth of h's first; and the R^2 of all of h on an affine function of p and on a polynomial of degree {FAITHFUL} "
              "(high where the affine is low: h a bent function of the sensor's position):", "",
              f"| setting | mode | dim h (count) | affine in p | the rest | dim p | runs with affine = dim p | R^2 of h, affine in p | degree {FAITHFUL} in p |",
              "|---|---|---|---|---|---|---|---|---|"]
    out_json["split"] = {}
    for name in found:
        res = rows[name]
        for mode in MODES:
            med = lambda key: float(np.median(list(per_run(res, mode, lambda r: r[key]).values())))
            same = sum(r["dim_h_affine"] == r["dim_p_count"] for r in res["runs"] if r["mode"] == mode)
            n = sum(r["mode"] == mode for r in res["runs"])
            e = out_json["split"].setdefault(name, {})[mode] = {
                "dim_h_count": med("dim_h_count"), "dim_h_affine": med("dim_h_affine"), "dim_h_rest": med("dim_h_rest"),
                "dim_p_count": med("dim_p_count"), "affine_is_dim_p": same, "r2_h_affine": med("r2_h_affine"),
                "r2_h_poly": med("r2_h_poly")}
            lines.append(f"| {name} | {mode} | {e['dim_h_count']:.0f} | {e['dim_h_affine']:.0f} | {e['dim_h_rest']:.0f} | "
                         f"{e['dim_p_count']:.0f} | {same} of {n} | {e['r2_h_affine']:.3f} | {e['r2_h_poly']:.3f} |")
    lines += ["", "The first motor's circle (its ends, -1 and +1, put the sensor at one place), per run, medians over the runs: h's "
              "distance between the grid's states that differ in that motor's end alone, over h's median distance between grid "
              "states (0: h closes the circle, as p does); and D0 and D10 on the whole grid and on its states away from the ends "
              f"(|m_1| <= {AWAY:.2g}), with the R^2 of h on an affine function of p there. A look taken after the vertical arm's "
              "orderings were seen to fail, not one of the study's claims:", "",
              "| setting | mode | gap between the ends | D0 | D0 away from the ends | D10 | D10 away from the ends | "
              "R^2 of h, affine in p, away from the ends |", "|---|---|---|---|---|---|---|---|"]
    out_json["wrap"] = {}
    for name, runs in found.items():
        if not all("wrap_gap" in runs[run][mode] for run in runs for mode in runs[run]):
            continue
        away = [{"run": r["run"], "mode": r["mode"], "D0": w["D0_away"], "D10": w["D10_away"]}
                for r in rows[name]["runs"] for w in [runs[str(r["run"])][r["mode"]]]]
        entry = out_json["wrap"][name] = {"claims_away": claim_tests(away)}
        for mode in MODES:
            med = lambda key: float(np.median([runs[run][mode][key] for run in runs if mode in runs[run]]))
            e = entry[mode] = {"wrap_gap": med("wrap_gap"), "D0_away": med("D0_away"), "D10_away": med("D10_away"),
                               "r2_affine_away": med("r2_affine_away"),
                               "D0": out_json["settings"][name]["medians"][mode]["D0"],
                               "D10": out_json["settings"][name]["medians"][mode]["D10"]}
            lines.append(f"| {name} | {mode} | {e['wrap_gap']:.3f} | {e['D0']:.4f} | {e['D0_away']:.4f} | {e['D10']:.4f} | "
                         f"{e['D10_away']:.4f} | {e['r2_affine_away']:.3f} |")
    lines += ["", "The paper's orderings per setting:", ""]
    for name, res in rows.items():
        lines += [f"{name}:", "", "```", format_tests(claim_tests(res["runs"])), "```", ""]
        if name in out_json["wrap"]:
            lines += [f"{name}, on the grid's states away from the first motor's ends (the look above):", "", "```",
                      format_tests(out_json["wrap"][name]["claims_away"]), "```", ""]
    out.mkdir(parents=True, exist_ok=True)
    figure(rows, out / "settings.png")
    (out / "table.md").write_text("\n".join(lines) + "\n")
    (out / "dimension.json").write_text(json.dumps(out_json, indent=1) + "\n")
    return out_json


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("docs/dimension"))
    parser.add_argument("--only", nargs="*", help="these settings only (in the file's order otherwise)")
    parser.add_argument("--report-only", action="store_true")
    parser.add_argument("--publish", type=Path, metavar="DOCS", help="copy OUT's results into DOCS and report there (runs nothing)")
    args = parser.parse_args(argv)
    if args.publish:
        publish(args.out, args.publish)
        print((args.publish / "table.md").read_text())
        return 0
    if not args.report_only:
        use_cpu_cores()
        for name in args.only or settings():
            if finished(args.out, name) is None:
                run(args.out, name)
    report(args.out)
    print((args.out / "table.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
