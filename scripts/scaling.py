"""How the sweep's cost grows with runs, transitions per room and epochs (three sizes each).

    python scripts/scaling.py [--out docs/scaling]

Each size is swept twice in this process and the second sweep is reported, so the figures are
the stages' own costs without compilation (the sweep's programs are cached per configuration).
Writes scaling.json and prints a Markdown table: seconds per stage, and total time relative to the
base size next to the size ratio (equal ratios mean linear growth).
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

from mjx_space.config import make_config
from mjx_space.devices import use_cpu_cores
from mjx_space.loop import run_sweep

BASE = {"n_runs": 2, "n_rooms": 10, "n_transitions": 1000, "n_epochs": 4, "chunk_epochs": 4, "n_alphas": 5}
AXES = {"n_runs": (2, 4, 8), "n_transitions": (1000, 2000, 4000), "n_epochs": (4, 8, 16)}


def measure(overrides: dict) -> dict:
    """Stage timings (s) of the second of two identical sweeps."""
    cfg = make_config({**BASE, **overrides})
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(2):
            res = run_sweep(cfg, Path(tmp) / str(i), "scaling", progress=False, log=lambda *_: None)
    return res["timings_s"] | {"devices": res["devices"]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, default=Path("docs/scaling"))
    args = parser.parse_args()
    use_cpu_cores()
    rows = []
    for axis, sizes in AXES.items():
        for size in sizes:
            t = measure({axis: size})
            rows.append({"axis": axis, "size": size, **t})
            print(json.dumps(rows[-1]), flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "scaling.json").write_text(json.dumps({"base": BASE, "rows": rows}, indent=1))
    print("\n| varied | size | data s | train s | metric s | total s | size ratio | time ratio |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        base = next(b for b in rows if b["axis"] == r["axis"] and b["size"] == AXES[r["axis"]][0])
        print(
            f"| {r['axis']} | {r['size']:,} | {r['data']:.1f} | {r['train']:.1f} | {r['metric']:.1f} | "
            f"{r['total']:.1f} | {r['size'] / base['size']:.0f}x | {r['total'] / base['total']:.2f}x |"
        )


if __name__ == "__main__":
    main()
