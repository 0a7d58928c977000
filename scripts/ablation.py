"""The ablation of the reference look: every part removed in turn, at the paper's size, the same seeds.

Settings: `defaults` (the reference look, static's base at the origin), `before` (the earlier
defaults: the plain look, no fine detail, Phong shading, one static base per room) and one setting
per part with that part alone set back: `no_look` (look: plain), `no_detail` (texture_detail: 0),
`no_shading` (shading: phong), `static_base_room`. Each setting is a sweep of --runs runs into
OUT/<setting>/ (resumable: a finished setting is skipped, an unfinished one continues from its
checkpoints). A setting whose configuration another sweep already ran (--reuse DIR ...; same seed,
same config but for more runs) takes that sweep's first runs instead: a run's numbers depend only
on the seed, its index and the config (tests/test_sweep.py). The ablation of the four differences
of the static-mode issue, made by an earlier version of this script, is in docs/ablation_static/.

    python scripts/ablation.py [--runs 8] [--out docs/ablation] [--reuse results/paper docs/paper_plain_look ...]
                               [--experiment paper] [--settings NAME ...]
    python scripts/ablation.py --report-only      # table and figure from what has finished
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
from scipy.stats import wilcoxon

from mjx_space.config import MODES, load_config, make_config, upgrade_recorded
from mjx_space.devices import use_cpu_cores
from mjx_space.results import FLAT, is_flat
from mjx_space.stats import claim_label, claim_tests

BEFORE = {"look": "plain", "texture_detail": 0.0, "shading": "phong", "static_base": "room"}
PARTS = {"look": ("no_look", "look"), "texture_detail": ("no_detail", "fine detail"),
         "shading": ("no_shading", "shading"), "static_base": ("static_base_room", "static base at the origin")}
SETTINGS: dict[str, dict] = {"defaults": {}, **{name: {key: BEFORE[key]} for key, (name, _) in PARTS.items()}, "before": BEFORE}
# Beyond the ablation proper (run with --settings): a difference from the reference that the defaults keep.
VARIANTS: dict[str, dict] = {"objects_replacement": {"objects": "replacement"}}
REFERENCE = "defaults"
LABELS = {"defaults": "defaults (all parts)", "before": "before: the earlier defaults, every part set back",
          **{name: f"without {what}" for name, what in PARTS.values()}}
LABELS["static_base_room"] = "static base per room"
LABELS["objects_replacement"] = "defaults, objects drawn with replacement"
TICKS = {"defaults": "defaults", "before": "earlier\ndefaults", "no_look": "without\nlook", "no_detail": "without\ndetail",
         "no_shading": "without\nshading", "static_base_room": "static base\nper room",
         "objects_replacement": "objects with\nreplacement"}


PRECISION = "bfloat16"  # the committed settings' and results/paper's, so that reruns on any CPU pair with them


def setting_config(name: str, n_runs: int, experiment: str = "paper"):
    """The config of one setting: the experiment (the paper's by default) with the setting's overrides, in PRECISION
    where the experiment leaves the precision to the machine (`precision: auto`)."""
    base = load_config(experiment).to_dict()
    base["precision"] = PRECISION if base["precision"] == "auto" else base["precision"]
    return make_config({**base, **{**SETTINGS, **VARIANTS}[name], "n_runs": n_runs}, where=f"ablation setting '{name}'")


def reusable(cfg, seed: int, dirs: list[Path]) -> dict | None:
    """The first cfg.n_runs runs of another sweep of cfg (but for its number of runs) at seed, if it has them.

    A finished sweep's results.json, or an unfinished one's checkpoints (its finished runs) will do.
    Configs recorded by earlier versions are read in today's keys (`upgrade_recorded`).
    """
    want = {**cfg.to_dict(), "n_runs": None}
    for d in dirs:
        for meta, runs_file in ((d / "results.json", d / "results.json"),
                                (d / "checkpoints" / "meta.json", d / "checkpoints" / "runs.json")):
            if not (meta.exists() and runs_file.exists()):
                continue
            ident = json.loads(meta.read_text())
            if {**make_config(upgrade_recorded(ident["config"])).to_dict(), "n_runs": None} != want or ident["seed"] != seed:
                continue
            done = json.loads(runs_file.read_text())
            runs = [r for r in (done["runs"] if isinstance(done, dict) else done) if r["run"] < cfg.n_runs]
            if len({r["run"] for r in runs}) < cfg.n_runs:
                continue
            runs.sort(key=lambda r: (r["run"], MODES.index(r["mode"])))
            return {"experiment": ident["experiment"], "config": cfg.to_dict(), "seed": seed, "from": str(d),
                    "runs": runs, "tests": claim_tests(runs)}
    return None


def run_setting(name: str, n_runs: int, seed: int, out: Path, reuse: list[Path], experiment: str = "paper") -> dict:
    """The results of one setting: from its folder, from a reusable sweep, or by running (resuming) it."""
    from mjx_space.loop import run_sweep

    cfg = setting_config(name, n_runs, experiment)
    folder = out / name
    path = folder / "results.json"
    if path.exists():
        res = json.loads(path.read_text())
        if make_config(upgrade_recorded(res["config"])).to_dict() == cfg.to_dict() and res["seed"] == seed:
            print(f"{name}: finished, kept", flush=True)
            return res
    found = reusable(cfg, seed, reuse)
    if found is not None:
        print(f"{name}: the first {n_runs} runs of {found['from']}", flush=True)
        folder.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(found, indent=1))
        return found
    print(f"{name}: running {n_runs} runs", flush=True)
    resume = (folder / "checkpoints" / "meta.json").exists()
    return run_sweep(cfg, folder, experiment=f"ablation:{name}", seed=seed, resume=resume, progress=False)


def by_run(res: dict, mode: str, measure: str) -> dict[int, float]:
    return {r["run"]: r[measure] for r in res["runs"] if r["mode"] == mode}


def flat_share(res: dict, mode: str) -> tuple[int, int]:
    """(runs whose h is flat, runs) in one mode (`results.is_flat`)."""
    sv = [r["sv_h"] for r in res["runs"] if r["mode"] == mode]
    return sum(is_flat(s) for s in sv), len(sv)


def table(results: dict[str, dict]) -> tuple[list[dict], str]:
    """Rows per setting and mode: D0 and D10 median [q25, q75], p against the defaults, h's singular values and flatness."""
    ref = results.get(REFERENCE)
    rows = []
    for name, res in results.items():
        for mode in MODES:
            row = {"setting": name, "mode": mode}
            for measure in ("D0", "D10"):
                v = by_run(res, mode, measure)
                x = np.array(list(v.values()))
                row[measure] = {"median": float(np.median(x)), "q25": float(np.quantile(x, 0.25)),
                                "q75": float(np.quantile(x, 0.75)), "n": int(x.size)}
                if ref is not None and name != REFERENCE:
                    r = by_run(ref, mode, measure)
                    ids = sorted(set(v) & set(r))
                    a, b = np.array([v[i] for i in ids]), np.array([r[i] for i in ids])
                    row[measure]["identical"] = bool(np.array_equal(a, b))
                    row[measure]["p_vs_defaults"] = None if row[measure]["identical"] else float(wilcoxon(a, b).pvalue)
                    row[measure]["median_diff_vs_defaults"] = float(np.median(a - b))
            sv = np.array([r["sv_h"] for r in res["runs"] if r["mode"] == mode])
            row["sv_h"] = [float(s) for s in np.median(sv, 0)]
            row["flat"] = list(flat_share(res, mode))
            rows.append(row)
    cell = lambda d: f"{d['median']:.4f} [{d['q25']:.4f}, {d['q75']:.4f}]"
    pcell = lambda d: "same runs" if d.get("identical") else ("" if d.get("p_vs_defaults") is None else f"{d['p_vs_defaults']:.2g}")
    lines = ["| setting | mode | D0 median [q25, q75] | p (D0) | D10 median [q25, q75] | p (D10) | h: centred singular values | h flat |",
             "|---|---|---|---|---|---|---|---|"]
    for row in rows:
        sv = ", ".join(f"{s:.0f}" for s in row["sv_h"])
        lines.append(f"| {LABELS[row['setting']]} | {row['mode']} | {cell(row['D0'])} | {pcell(row['D0'])} | "
                     f"{cell(row['D10'])} | {pcell(row['D10'])} | {sv} | {row['flat'][0]} of {row['flat'][1]} |")
    tests = {name: claim_tests(res["runs"]) for name, res in results.items()}
    first = next(iter(tests.values()))
    lines += ["", "p: two-sided paired Wilcoxon signed-rank test against the defaults, pairing runs by index (same seeds);",
              "`same runs`: the setting does not touch this mode, and its numbers equal the defaults'. h flat: third",
              f"centred singular value of h on the grid under {FLAT} x the second.", "",
              "The paper's claims within each setting (one-sided paired Wilcoxon p; `<= 1.25 x`: non-inferiority with that",
              "margin, the test of log(a / b) < log(1.25); **bold**: the claim is not shown at p < 0.01):", "",
              "| setting | " + " | ".join(claim_label(t) for t in first) + " |", "|---|" + "---|" * len(first)]
    for name, ts in tests.items():
        lines.append(f"| {LABELS[name]} | " + " | ".join(f"{t['p']:.2g}" if t["holds"] else f"**{t['p']:.2g}**" for t in ts) + " |")
    lines += effects(results)
    return rows, "\n".join(lines) + "\n"


def paired_change(a: dict, b: dict, mode: str, measure: str) -> float:
    """The median over runs of a's measure minus b's, runs paired by index."""
    x, y = by_run(a, mode, measure), by_run(b, mode, measure)
    ids = sorted(set(x) & set(y))
    return float(np.median([x[i] - y[i] for i in ids]))


def effects(results: dict[str, dict]) -> list[str]:
    """What each part is worth: D's median paired rise when it alone is taken out of the defaults, beside the whole change."""
    if REFERENCE not in results:
        return []
    ref = results[REFERENCE]
    outs = [name for name, _ in PARTS.values() if name in results]
    cols = [(mode, m) for mode in MODES for m in ("D0", "D10")]
    lines = ["", "What each part is worth: the median paired change of D when it alone is taken out of the defaults",
             "(setting minus defaults), the sum of those, and the whole change (before minus defaults):", "",
             "| taken out | " + " | ".join(f"{mode} {m}" for mode, m in cols) + " |", "|---|" + "---|" * len(cols)]
    for n in outs:
        lines.append(f"| {LABELS[n]} | " + " | ".join(f"{paired_change(results[n], ref, mode, m):+.4f}" for mode, m in cols) + " |")
    lines.append("| sum of the above | " + " | ".join(
        f"{sum(paired_change(results[n], ref, mode, m) for n in outs):+.4f}" for mode, m in cols) + " |")
    if "before" in results:
        lines.append("| all at once (before) | " + " | ".join(
            f"{paired_change(results['before'], ref, mode, m):+.4f}" for mode, m in cols) + " |")
    return lines


def figure(results: dict[str, dict], path: Path) -> None:
    """D0 and D10 of every run per mode and setting, runs joined across settings, medians as bars."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(results)
    fig, axes = plt.subplots(2, 3, figsize=(13, 7), sharey="row")
    for i, measure in enumerate(("D0", "D10")):
        for j, mode in enumerate(MODES):
            ax = axes[i, j]
            runs = sorted(set.intersection(*(set(by_run(results[n], mode, measure)) for n in names)))
            grid = np.array([[by_run(results[n], mode, measure)[r] for n in names] for r in runs])
            for row in grid:
                ax.plot(range(len(names)), row, color="0.8", lw=0.7, zorder=1)
            for k, n in enumerate(names):
                v = list(by_run(results[n], mode, measure).values())
                ax.scatter(np.full(len(v), k), v, s=12, color="C0" if n != REFERENCE else "C3", zorder=2)
                ax.hlines(np.median(v), k - 0.3, k + 0.3, color="k", lw=2, zorder=3)
            ax.set_xticks(range(len(names)), [TICKS[n] for n in names], fontsize=8)
            ax.set_title(f"{mode}: {measure}")
            ax.set_yscale("log")
            ax.grid(axis="y", alpha=0.3)
            if j == 0:
                ax.set_ylabel(f"{measure} of each run (log scale; lower: h closer to p)", fontsize=9)
    n = len(by_run(results[names[0]], MODES[0], "D0"))
    fig.suptitle(f"Ablation of the reference look: each part taken out in turn ({n} runs at the paper's size; "
                 "dots: runs, lines join a run across settings, bars: medians)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--runs", type=int, default=8)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--experiment", default="paper", help="the sizes to run at (default: the paper's)")
    parser.add_argument("--out", type=Path, default=Path("docs/ablation"))
    parser.add_argument("--reuse", type=Path, nargs="*", default=[Path("results/paper"), Path("docs/paper_plain_look")],
                        help="sweeps whose first runs may stand for a setting (default: the paper sweeps, now and before)")
    parser.add_argument("--settings", nargs="*", default=list(SETTINGS), choices=list(SETTINGS) + list(VARIANTS))
    parser.add_argument("--report-only", action="store_true", help="only tabulate the settings that have finished")
    args = parser.parse_args(argv)
    use_cpu_cores()
    if args.runs < 2:
        print("error: --runs must be at least 2 (paired tests)", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    results = {}
    for name in args.settings:
        if args.report_only:
            path = args.out / name / "results.json"
            found = reusable(setting_config(name, args.runs, args.experiment), args.seed, args.reuse)
            if path.exists():
                results[name] = json.loads(path.read_text())
            elif found is not None:
                results[name] = found
            continue
        results[name] = run_setting(name, args.runs, args.seed, args.out, args.reuse, args.experiment)
    if not results:
        print("error: no setting has finished yet", file=sys.stderr)
        return 2
    rows, md = table(results)
    (args.out / "ablation.json").write_text(json.dumps({"runs": args.runs, "seed": args.seed, "rows": rows}, indent=1))
    (args.out / "table.md").write_text(md)
    figure(results, args.out / "ablation.png")
    print(md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
