"""The robustness study: the paper's claims in every `robust_*` experiment, beside the defaults.

    python scripts/robustness.py [--out docs/robustness] [--only NAME ...]   # runs what is unfinished, then reports
    python scripts/robustness.py --report-only
    python scripts/robustness.py --report-only --as-recorded --baseline docs/paper_plain_look   # as measured, at the previous defaults

Every experiment of the package's experiments file whose name starts with `robust_` is a variant
(one knob changed from the defaults, at the paper's data size, 10 runs). Each is a sweep into
OUT/<name>/: a finished one (results.json of the same config and seed) is skipped, an unfinished
one resumes from its checkpoints. The baseline is the first runs of the `paper` sweep
(results/paper; a run's numbers depend only on the seed, its index and the config). The report is
OUT/table.md (medians per mode, the five claims' one-sided p-values, whether each is shown at p < 0.01),
OUT/verdicts.md (the README's table: whether each claim holds, per variant), OUT/robustness.json
and OUT/robustness.png (per variant and claim: its p, the ratio of medians, the verdict). A variant with a turning camera gets a
second row, "NAME (pose)": D measured against the configuration (x, y, r cos yaw, r sin yaw)
instead of the positions.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from mjx_space.config import MODES, Config, load_config, load_experiments, make_config, upgrade_recorded
from mjx_space.devices import use_cpu_cores
from mjx_space.stats import ALPHA, MARGIN, claim_label, claim_tests, holds, verdict

BASELINE = "paper"
BASELINE_PRECISION = "bfloat16"  # results/paper's: variants train in it too, so that their runs pair with the baseline's on any CPU
SIZES = ("n_runs", "n_rooms", "n_transitions", "n_epochs", "grid_n")


def variant_config(name: str) -> Config:
    """A variant's config: its experiment at the baseline's precision (`precision: auto` would differ between CPUs)."""
    cfg = load_config(name)
    return cfg.replace(precision=BASELINE_PRECISION) if cfg.precision == "auto" else cfg


def variants() -> list[str]:
    """The study's experiments, in the file's order."""
    return [name for name in load_experiments() if name.startswith("robust_")]


def finished(out: Path, name: str, seed: int, as_recorded: bool = False) -> dict | None:
    """The results of a finished sweep of experiment name in out/name, if its config is today's (or whatever it was, as_recorded)."""
    path = out / name / "results.json"
    if not path.exists():
        return None
    res = json.loads(path.read_text())
    same = as_recorded or make_config(upgrade_recorded(res["config"])).to_dict() == variant_config(name).to_dict()
    return {**res, "tests": claim_tests(res["runs"])} if same and res["seed"] == seed else None


def run(out: Path, name: str, seed: int) -> dict:
    """Run (or resume) one variant's sweep."""
    from mjx_space.loop import run_sweep

    folder = out / name
    resume = (folder / "checkpoints" / "meta.json").exists() and not (folder / "results.json").exists()
    print(f"{name}: {'resuming' if resume else 'running'} into {folder}", file=sys.stderr, flush=True)
    return run_sweep(variant_config(name), folder, name, seed=seed, resume=resume, progress=True,
                     log=lambda line: print(line, file=sys.stderr))


def baseline(n_runs: int, seed: int, folder: Path = Path("results") / BASELINE) -> dict | None:
    """The first n_runs runs of the paper sweep at the defaults, as a results dict."""
    path = folder / "results.json"
    if not path.exists():
        return None
    res = json.loads(path.read_text())
    if res["seed"] != seed:
        return None
    runs = [r for r in res["runs"] if r["run"] < n_runs]
    return {"experiment": f"{BASELINE} (runs 0-{n_runs - 1})", "config": res["config"], "runs": runs, "tests": claim_tests(runs)}


def medians(res: dict) -> dict:
    """Median D0 and D10 per mode."""
    return {m: {k: float(np.median([r[k] for r in res["runs"] if r["mode"] == m])) for k in ("D0", "D10")}
            for m in MODES if any(r["mode"] == m for r in res["runs"])}


def against_pose(res: dict) -> dict | None:
    """A turning camera's results measured against the configuration: D0_pose, D10_pose read as D0, D10 (None without them)."""
    if not res["runs"] or "D0_pose" not in res["runs"][0]:
        return None
    runs = [{**r, "D0": r["D0_pose"], "D10": r["D10_pose"]} for r in res["runs"]]
    return {**res, "experiment": f"{res['experiment']} (against the pose)", "runs": runs,
            "tests": [t for t in claim_tests(runs) if t["measure"] in ("D0", "D10")]}


def table(rows: dict[str, dict]) -> str:
    """Markdown: per variant the medians, and each claim's p with whether it holds."""
    claims = list(dict.fromkeys(claim_label(t) for res in rows.values() for t in res["tests"] if t["measure"] in ("D0", "D10")))
    head = "| variant | runs | " + " | ".join(f"{m} D0 / D10" for m in MODES) + " | " + " | ".join(claims) + " |"
    lines = [head, "|" + "---|" * (2 + len(MODES) + len(claims))]
    for name, res in rows.items():
        med = medians(res)
        n = len({r["run"] for r in res["runs"]})
        cells = [f"{med[m]['D0']:.4f} / {med[m]['D10']:.4f}" if m in med else "" for m in MODES]
        tests = {claim_label(t): t for t in res["tests"]}
        cells += [f"{tests[c]['p']:.2g} {verdict(tests[c]) if holds(tests[c]) else '**' + verdict(tests[c]) + '**'}"
                  if c in tests else "" for c in claims]
        lines.append(f"| {name} | {n} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def label(name: str, res: dict, default: dict | None = None) -> str:
    """A row's name for readers: the keys the variant changes from the defaults row's config (sizes left out)."""
    if name == "defaults":
        return f"defaults (`{BASELINE}`, runs 0-{max(r['run'] for r in res['runs'])})"
    default = default or Config().to_dict()
    changed = [f"`{k}` {str(v).lower() if isinstance(v, bool) else v}" for k, v in make_config(upgrade_recorded(res["config"])).to_dict().items()
               if k not in SIZES and v != default[k]]
    return ", ".join(changed) + (", D against the pose" if name.endswith("(pose)") else "")


def verdicts(rows: dict[str, dict]) -> str:
    """Markdown: each claim's verdict with its p, and static's median D0; variants alike in every cell share a row."""
    short = {"nominal": "nom", "static": "stat", "dynamic": "dyn"}
    claims = list(dict.fromkeys(claim_label(t) for res in rows.values() for t in res["tests"] if t["measure"] in ("D0", "D10")))
    groups: dict[tuple, list[tuple[str, str]]] = {}
    base = rows.get("defaults", {}).get("config")
    default = {**make_config(upgrade_recorded(base)).to_dict(), "n_runs": None} if base else None
    for name, res in rows.items():
        tests = {claim_label(t): t for t in res["tests"]}
        cells = tuple((f"{verdict(tests[c])} ({tests[c]['p']:.2g})" if holds(tests[c]) else f"**{verdict(tests[c])}** ({tests[c]['p']:.2g})")
                      if c in tests else "" for c in claims)
        static = medians(res).get("static", {}).get("D0")
        groups.setdefault((name == "defaults", *cells), []).append((label(name, res, default), "" if static is None else f"{static:.3f}"))
    lines = ["| variant | " + " | ".join(" ".join(short.get(w, w) for w in c.split()) for c in claims) + " | static D0 |",
             "|---|" + "---|" * (len(claims) + 1)]
    for (_, *cells), members in groups.items():
        lines.append(f"| {'; '.join(m[0] for m in members)} | " + " | ".join(cells) + f" | {', '.join(m[1] for m in members)} |")
    return "\n".join(lines)


def figure(rows: dict[str, dict], path: Path, title: str) -> None:
    """The claims between modes per variant: one cell per (variant, claim), its p and the ratio of medians a / b, coloured by verdict."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    claims = list(dict.fromkeys(claim_label(t) for res in rows.values() for t in res["tests"] if t["measure"] in ("D0", "D10")))
    names = list(rows)
    colour = {True: "#b7e1b0", False: "#f4a7a0", None: "#eeeeee"}
    fig, ax = plt.subplots(figsize=(11, 0.42 * len(names) + 1.6), layout="constrained")
    for i, name in enumerate(names):
        tests = {claim_label(t): t for t in rows[name]["tests"]}
        for j, claim in enumerate(claims):
            t = tests.get(claim)
            ok = None if t is None else holds(t)
            ax.add_patch(plt.Rectangle((j, i), 1, 1, facecolor=colour[ok], edgecolor="white", lw=2))
            if t is not None:
                ax.text(j + 0.5, i + 0.5, f"p {t['p']:.2g}   a/b {t['median_a'] / t['median_b']:.2f}", ha="center",
                        va="center", fontsize=9)
    ax.set_xlim(0, len(claims))
    ax.set_ylim(len(names), 0)
    ax.set_xticks(np.arange(len(claims)) + 0.5, [c.replace(" nominal", "\nnominal").replace(" static <", "\nstatic <")
                                                  for c in claims], fontsize=9)
    ax.xaxis.tick_top()
    ax.set_yticks(np.arange(len(names)) + 0.5, [n.removeprefix("robust_") for n in names], fontsize=9)
    ax.tick_params(length=0)
    for side in ax.spines.values():
        side.set_visible(False)
    ax.legend(handles=[Patch(color=colour[True], label=f"the claim is shown (one-sided p < {ALPHA}; <= {MARGIN:g} x: non-inferiority)"),
                       Patch(color=colour[False], label="it is not shown at this run count")],
              loc="upper center", bbox_to_anchor=(0.5, 0), ncol=2, fontsize=9, frameon=False)
    ax.set_title(title, fontsize=9, pad=34)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, default=Path("docs/robustness"))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--only", nargs="*", help="run only these variants (the report takes every finished one)")
    parser.add_argument("--report-only", action="store_true", help="no sweeps: report what has finished")
    parser.add_argument("--as-recorded", action="store_true",
                        help="with --report-only: take finished variants whatever defaults they ran at (pair with --baseline)")
    parser.add_argument("--baseline", type=Path, default=Path("results") / BASELINE,
                        help="the paper sweep whose first runs are the defaults row (default: results/paper)")
    args = parser.parse_args(argv)
    use_cpu_cores()
    names = variants()
    for name in args.only or []:
        if name not in names:
            parser.error(f"--only: no variant {name!r} (variants: {', '.join(names)})")
    if not args.report_only:
        for name in args.only or names:
            if finished(args.out, name, args.seed) is None:
                run(args.out, name, args.seed)
    done = {}
    for name in names:
        if (res := finished(args.out, name, args.seed, args.as_recorded and args.report_only)) is not None:
            done[name] = res
            if (pose := against_pose(res)) is not None:
                done[f"{name} (pose)"] = pose
    if not done:
        print("no variant has finished yet", file=sys.stderr)
        return 0
    n_runs = min(len({r["run"] for r in res["runs"]}) for res in done.values())
    base = baseline(n_runs, args.seed, args.baseline)
    rows = ({"defaults": base} if base else {}) | done
    args.out.mkdir(parents=True, exist_ok=True)
    md = table(rows)
    (args.out / "table.md").write_text(md + "\n")
    (args.out / "verdicts.md").write_text(verdicts(rows) + "\n")
    (args.out / "robustness.json").write_text(json.dumps(
        {name: {"experiment": res["experiment"], "config": res["config"], "medians": medians(res), "tests": res["tests"],
                "holds": {claim_label(t): holds(t) for t in res["tests"]}} for name, res in rows.items()}, indent=1))
    looks = sorted({make_config(upgrade_recorded(res["config"])).look for res in rows.values()})
    when = (f"as recorded: look {', '.join(looks)}{' (the previous look)' if looks == ['plain'] else ''}; "
            f"baseline {args.baseline}" if args.as_recorded else "at today's defaults")
    figure(rows, args.out / "robustness.png", f"The paper's claims per variant, 10 runs each ({when})")
    print(md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
