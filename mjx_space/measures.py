"""The measure extension point: named numbers of a trained h, recorded per run beside D0 and D10.

A measure is a function `measure(h, p, grid_m) -> {name: scalar}` of h on the evaluation grid (N, dim_h),
the sensor's positions there (N, 2 or 3) and the grid's motor states (N, n_motors), pure JAX (it runs
inside the evaluation's compiled program), registered by name (`plugins.register("measure", NAME)`) and
picked by a config's `measures`. Its numbers go into results.json and results.csv under their names, the
summary gives their medians, and `stats.paired_claim` tests them between modes. None is built in: D0,
D10, the singular values and the dimension estimates are always recorded.
"""

from __future__ import annotations

from mjx_space.plugins import get
from mjx_space.types import MeasureFn

Measure = MeasureFn


def measure(name: str) -> Measure:
    """The measure registered as name."""
    return get("measure", name)
