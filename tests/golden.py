"""Today's numbers bit for bit, per CPU: digests of a small exploration, the evaluation grid and smoke's D.

`python tests/golden.py` records this CPU's file (tests/data/golden/CPU_KEY.json, the key of
`devices.cpu_info`, which changes with any CPU flag); tests/test_golden.py and tests/test_sweep.py compare
against it where this CPU has one. On one CPU the same code gives the same bits: a refactoring that is
meant to change nothing (a new body, a new extension point) must leave every digest as it was.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import numpy as np

DIR = Path(__file__).parent / "data" / "golden"
N_ROOMS, N_TRANSITIONS = 2, 32


def digest(x) -> str:
    """sha256 of an array's dtype, shape and bytes."""
    a = np.ascontiguousarray(np.asarray(x))
    return hashlib.sha256(f"{a.dtype}{a.shape}".encode() + a.tobytes()).hexdigest()


def exploration_digests() -> dict[str, str]:
    """A small exploration at today's defaults (seed 0, every mode) and the 7^4 grid's positions."""
    import jax

    from mjx_space.explore import explore, grid_positions

    rooms, data = explore(jax.random.PRNGKey(0), N_ROOMS, N_TRANSITIONS)
    out = {f"data.{k}": digest(v) for k, v in vars(data).items()}
    out |= {f"rooms.{k}": digest(v) for k, v in vars(rooms).items() if hasattr(v, "shape")}
    grid_m, grid_p = grid_positions(7)
    return out | {"grid_m": digest(grid_m), "grid_p": digest(grid_p)}


def smoke_numbers(results: dict) -> dict[str, str]:
    """Each (run, mode)'s D0, D10 and final loss of a smoke sweep, as exact float reprs."""
    return {f"{r['run']}.{r['mode']}.{k}": repr(r[k]) for r in results["runs"] for k in ("D0", "D10", "final_loss")}


def path() -> Path:
    """This CPU's golden file."""
    from mjx_space.devices import cpu_info

    return DIR / f"{cpu_info()['key']}.json"


def main() -> int:
    import tempfile

    from mjx_space.devices import cpu_info, use_cpu_cores
    from mjx_space.experiments import load_config
    from mjx_space.loop import run_sweep

    use_cpu_cores()
    with tempfile.TemporaryDirectory() as tmp:
        res = run_sweep(load_config("smoke"), Path(tmp), "smoke", seed=0, progress=False, log=lambda *_: None)
    record = {
        "cpu": cpu_info()["model"],
        "cpu_flags": cpu_info()["flags"],
        "exploration": exploration_digests(),
        "smoke": smoke_numbers(res),
    }
    DIR.mkdir(parents=True, exist_ok=True)
    path().write_text(json.dumps(record, indent=1) + "\n")
    print(path())
    return 0


if __name__ == "__main__":
    sys.exit(main())
