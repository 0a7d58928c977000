"""When has h emerged? The criterion of the emergence map, and each committed setting's emergence rate.

    python -m mjx_space.emergence docs/controls docs/dimension_estimators/planar ...

(a study's folder stands for each of its finished settings.)

A run's h has *emerged* in a mode when both hold:
1. its D0 is below the chance level of its own architecture: the CHANCE_PERCENTILE-th percentile of the D0 that the
   same runs (the setting's seed and run indices) give at their initial weights, the `untrained` control, which needs
   no exploration and no training, so every setting (every cell of a grid) has its own;
2. h is flat, of the dimension of the sensor's space: TwoNN's estimate of h's dimension on the run's motor sample
   (threshold-free: the ratio of each point's two nearest neighbours' distances) within FLAT_TOLERANCE of the
   dimension of p (TwoNN of p on the same sample, rounded to the nearest integer).

FLAT_TOLERANCE is half a dimension: the nearest integer to h's estimate is p's dimension. The rate over a setting's
runs comes with its Wilson 95% interval (`inference.rate`). Each setting's chance level is written beside its results
(`chance.json`) the first time, since it compiles the network's evaluation.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import jax
import numpy as np

from mjx_space import devices
from mjx_space.config import Config, make_config, upgrade_recorded
from mjx_space.files import atomic_write
from mjx_space.inference import rate
from mjx_space.run import run_key
from mjx_space.shape import of_sweep
from mjx_space.train import make_train

CHANCE_PERCENTILE = 5.0
FLAT_TOLERANCE = 0.5
CHANCE = "chance.json"


def chance_d0(cfg: Config, seed: int, n_runs: int) -> np.ndarray:
    """D0 of each run's initial weights (runs 0..n_runs-1 of seed): what the `untrained` control records, without
    its exploration."""
    cfg = cfg.replace(modes=[cfg.modes[0]], objective="untrained")
    train = make_train(cfg)
    start, evaluate = train.start, train.evaluate
    keys = jax.numpy.stack([run_key(seed, run) for run in range(n_runs)])
    d0 = jax.jit(jax.vmap(lambda k: evaluate(jax.tree.map(lambda x: x[0], start(k).params))["D0"]))(keys)
    return np.asarray(d0, np.float64)


def threshold(d0_untrained: np.ndarray) -> float:
    """The chance level a trained run's D0 must be below: the CHANCE_PERCENTILE-th percentile of the untrained D0."""
    return float(np.percentile(np.asarray(d0_untrained, np.float64), CHANCE_PERCENTILE))


def emerged(d0: float, twonn_h: float, twonn_p: float, chance: float) -> bool:
    """The criterion for one run and mode: D0 below the chance level and h of p's dimension by TwoNN."""
    return bool(d0 < chance and abs(twonn_h - round(twonn_p)) < FLAT_TOLERANCE)


def chance_of(folder: Path) -> dict:
    """A finished setting's chance level: read from its CHANCE file, else computed from its results' config, seed and
    run count and written there."""
    folder = Path(folder)
    if (folder / CHANCE).exists():
        return json.loads((folder / CHANCE).read_text())
    results = json.loads((folder / "results.json").read_text())
    cfg = make_config(upgrade_recorded(results["config"]))
    d0 = chance_d0(cfg, int(results["seed"]), cfg.n_runs)
    out = {"percentile": CHANCE_PERCENTILE, "threshold": threshold(d0), "d0_untrained": d0.tolist()}
    atomic_write(folder / CHANCE, json.dumps(out) + "\n")
    return out


def of_setting(folder: Path, chance: float | None = None) -> dict[str, dict]:
    """{mode: rate(...) with the threshold and each run's verdict} of a finished setting that keeps every run's h."""
    folder = Path(folder)
    results = json.loads((folder / "results.json").read_text())
    modes = tuple(dict.fromkeys(r["mode"] for r in results["runs"]))
    shape = of_sweep(folder, modes)
    if shape is None:
        raise ValueError(f"{folder}: keeps no run's h (neither {folder / 'runs_h.npz'} nor its checkpoints)")
    chance = chance_of(folder)["threshold"] if chance is None else chance
    out = {}
    for mode in modes:
        verdicts = {}
        for r in results["runs"]:
            if r["mode"] != mode:
                continue
            ids = shape[str(r["run"])][mode]
            verdicts[r["run"]] = emerged(r["D0"], ids["id_twonn_h"], ids["id_twonn_p"], chance)
        out[mode] = rate(sum(verdicts.values()), len(verdicts)) | {"threshold": chance, "runs": verdicts}
    return out


def settings(folder: Path) -> list[Path]:
    """The finished settings a folder names: itself if it holds results, else each of its folders that does."""
    if (folder / "results.json").exists():
        return [folder]
    inside = sorted(f for f in folder.glob("*/") if (f / "results.json").exists()) if folder.is_dir() else []
    if not inside:
        raise ValueError(f"{folder}: not a finished setting or study (no results.json in it or its folders)")
    return inside


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m mjx_space.emergence", description=__doc__.split("\n")[0])
    parser.add_argument("folders", type=Path, nargs="+", help="finished settings that keep every run's h")
    args = parser.parse_args(argv)
    devices.use_cpu_cores()
    print(f"{'setting':40s} {'mode':8s} {'chance D0':>9s} {'emerged':>8s} {'rate [Wilson 95%]':>22s}")
    try:
        folders = [f for given in args.folders for f in settings(given)]
        for folder in folders:
            for mode, r in of_setting(folder).items():
                interval = f"{r['rate']:.2f} [{r['low']:.2f}, {r['high']:.2f}]"
                print(f"{str(folder):40s} {mode:8s} {r['threshold']:9.4f} {r['hits']:>4d}/{r['n']:<3d} {interval:>22s}")
    except (OSError, ValueError, KeyError) as e:
        print(str(e).splitlines()[0], file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
