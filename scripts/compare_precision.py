"""Paired comparison of training precisions: do D0 and D10 change when the products run in bfloat16?

    python scripts/compare_precision.py [--experiment quick] [--runs 10] [--out runs/precision]

Runs the same experiment (same seed, so the same rooms, motor draws and initial weights per run)
in float32 and in bfloat16, and prints, per mode and measure, the medians, the median paired
difference and the two-sided Wilcoxon signed-rank p-value, plus each sweep's training time.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from scipy.stats import wilcoxon

from mjx_space.config import load_config, make_config
from mjx_space.sweep import run_sweep


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--experiment", default="quick")
    parser.add_argument("--runs", type=int, default=10)
    parser.add_argument("--out", type=Path, default=Path("runs/precision"))
    args = parser.parse_args()
    base = load_config(args.experiment).to_dict()
    res = {}
    for precision in ("float32", "bfloat16"):
        cfg = make_config({**base, "n_runs": args.runs, "precision": precision})
        res[precision] = run_sweep(cfg, args.out / precision, f"{args.experiment}-{precision}", seed=0, progress=False)
    rows = []
    for mode in base["modes"]:
        for key in ("D0", "D10"):
            a, b = (np.array([r[key] for r in res[p]["runs"] if r["mode"] == mode]) for p in ("float32", "bfloat16"))
            p = wilcoxon(a, b).pvalue if np.any(a != b) else 1.0
            rows.append({"mode": mode, "measure": key, "float32": float(np.median(a)), "bfloat16": float(np.median(b)),
                         "median_diff": float(np.median(b - a)), "wilcoxon_p": float(p), "n": int(a.size)})
    print(f"{'mode':8s} {'':4s} {'float32':>9s} {'bfloat16':>9s} {'diff':>9s} {'p':>7s}")
    for r in rows:
        print(f"{r['mode']:8s} {r['measure']:4s} {r['float32']:9.4f} {r['bfloat16']:9.4f} {r['median_diff']:+9.4f} {r['wilcoxon_p']:7.3f}")
    for p in res:
        print(f"{p}: train {res[p]['timings_s']['train']:.1f} s, total {res[p]['timings_s']['total']:.1f} s")
    (args.out / "comparison.json").write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
