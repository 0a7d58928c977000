"""A sweep against the reference pipeline's numbers, and (optionally) run by run against an earlier sweep.

    python -m mjx_space.reference results/paper [--before docs/paper_plain_look] [--json OUT.json]

Prints markdown: per mode the medians [q25, q75] of D0 and D10, the final loss, h's centred singular
values (median over runs) and the share of runs whose h is flat (third singular value under a tenth
of the second); the ratio of each median to the reference's (its pipeline run unchanged on our
machines, 4 trials at full size, the paper's formula; docs/reference.md) with the issue's targets;
the paper's claims (mjx_space.stats, p < 0.01); and with --before, the paired comparison (same
seeds, two-sided Wilcoxon). Works on a finished sweep (results.json) or an unfinished one
(checkpoints/runs.json: its finished runs).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
from scipy.stats import wilcoxon

from mjx_space.config import MODES
from mjx_space.results import is_flat
from mjx_space.stats import MARGIN, claim_label, claim_tests, verdict, way

_REF = json.loads(Path(__file__).with_name("reference.json").read_text())["figure2_medians"]
REFERENCE = {m: {**v, "flat": tuple(_REF["flat"][m])} for m, v in _REF["medians"].items()}  # its 4 trials' medians
TARGET_D0 = {"nominal": 1.2, "static": 1.5, "dynamic": 1.2}  # within this factor of the reference's median


def load_runs(folder: Path) -> list[dict]:
    """The finished runs of a sweep folder."""
    path = folder / "results.json"
    if path.exists():
        return json.loads(path.read_text())["runs"]
    done = json.loads((folder / "checkpoints" / "runs.json").read_text())
    return done["runs"] if isinstance(done, dict) else done


def per_mode(runs: list[dict], mode: str, key: str) -> dict[int, float]:
    return {r["run"]: r[key] for r in runs if r["mode"] == mode}


def summary(runs: list[dict]) -> dict:
    """Per mode: D0 and D10 medians and quartiles, final loss, singular values, flat share, ratios to the reference."""
    out = {}
    for mode in MODES:
        rs = [r for r in runs if r["mode"] == mode]
        if not rs:
            continue
        row = {"n": len(rs)}
        for key in ("D0", "D10"):
            v = np.array([r[key] for r in rs])
            row[key] = [float(np.median(v)), float(np.quantile(v, 0.25)), float(np.quantile(v, 0.75))]
            row[f"{key}_ratio"] = row[key][0] / REFERENCE[mode][key]
        row["final_loss"] = float(np.median([r["final_loss"] for r in rs]))
        sv = np.array([r["sv_h"] for r in rs])
        row["sv_h"] = [float(x) for x in np.median(sv, 0)]
        row["flat"] = sum(is_flat(s) for s in sv)
        row["D0_within_target"] = bool(1 / TARGET_D0[mode] <= row["D0_ratio"] <= TARGET_D0[mode])
        out[mode] = row
    return out


def paired(now: list[dict], before: list[dict]) -> list[dict]:
    """Per mode and measure: medians before and now over the shared runs, lower-now count, two-sided Wilcoxon p."""
    rows = []
    for mode in MODES:
        for key in ("D0", "D10"):
            a, b = per_mode(before, mode, key), per_mode(now, mode, key)
            ids = sorted(set(a) & set(b))
            if len(ids) < 2:
                continue
            x, y = np.array([a[i] for i in ids]), np.array([b[i] for i in ids])
            rows.append(
                {
                    "mode": mode,
                    "measure": key,
                    "n": len(ids),
                    "before": float(np.median(x)),
                    "now": float(np.median(y)),
                    "median_diff": float(np.median(y - x)),
                    "lower_now": int(np.sum(y < x)),
                    "p": float(wilcoxon(x, y).pvalue) if np.any(x != y) else 1.0,
                }
            )
    return rows


def markdown(s: dict, tests: list[dict], pairs: list[dict] | None, runs: list[dict]) -> str:
    q = lambda v: f"{v[0]:.4f} [{v[1]:.4f}, {v[2]:.4f}]"
    lines = [
        (
            "| mode | runs | D0 | D0 / reference's | D10 | D10 / reference's | final loss | h: centred singular values"
            " | h flat (reference's) |"
        ),
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for mode, r in s.items():
        ref = REFERENCE[mode]
        lines.append(
            f"| {mode} | {r['n']} | {q(r['D0'])} | {r['D0_ratio']:.2f} (target within {TARGET_D0[mode]}x:"
            f" {'yes' if r['D0_within_target'] else '**no**'}) | {q(r['D10'])} | {r['D10_ratio']:.2f} |"
            f" {r['final_loss']:.3f} | {', '.join(f'{x:.0f}' for x in r['sv_h'])} | {r['flat']} of {r['n']}"
            f" ({ref['flat'][0]} of {ref['flat'][1]}) |"
        )
    lines += [
        "",
        (
            f"One-sided paired Wilcoxon tests; `<= {MARGIN:g} x`: non-inferiority with that margin (the test of "
            f"log(a / b) < log({MARGIN:g}))."
        ),
        "",
        "| claim of the paper | median a | median b | a / b | p | verdict (p < 0.01) |",
        "|---|---|---|---|---|---|",
    ]
    for t in tests:
        lines.append(
            f"| {claim_label(t)} | {t['median_a']:.4f} | {t['median_b']:.4f} | {t['ratio']:.2f} | {t['p']:.2g} | "
            f"{verdict(t) if t['holds'] else '**' + verdict(t) + '**'} ({way(t)}) |"
        )
    if pairs:
        lines += [
            "",
            "| mode | measure | before | now | median paired change | lower now in | p (two-sided) |",
            "|---|---|---|---|---|---|---|",
        ]
        for r in pairs:
            lines.append(
                f"| {r['mode']} | {r['measure']} | {r['before']:.4f} | {r['now']:.4f} | {r['median_diff']:+.4f} | "
                f"{r['lower_now']} of {r['n']} | {r['p']:.2g} |"
            )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m mjx_space.reference", description=__doc__.split("\n")[0])
    parser.add_argument("sweep", type=Path)
    parser.add_argument("--before", type=Path, help="an earlier sweep of the same seed to pair run by run")
    parser.add_argument("--json", type=Path, help="also write the numbers here")
    args = parser.parse_args(argv)
    try:
        runs = load_runs(args.sweep)
        before = load_runs(args.before) if args.before else None
    except FileNotFoundError as e:
        print(f"error: no finished runs there ({e.filename})", file=sys.stderr)
        return 2
    s, tests = summary(runs), claim_tests(runs)
    pairs = paired(runs, before) if before is not None else None
    print(markdown(s, tests, pairs, runs))
    if args.json:
        args.json.write_text(
            json.dumps({"sweep": str(args.sweep), "summary": s, "tests": tests, "paired": pairs}, indent=1) + "\n"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
