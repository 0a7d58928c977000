"""Argument checks that raise ValueError naming the argument: shapes at trace time, values when concrete."""

from __future__ import annotations

import jax
import numpy as np


def _shape(x) -> tuple:
    return tuple(np.shape(x)) if not hasattr(x, "shape") else tuple(x.shape)


def is_concrete(x) -> bool:
    """True when x holds values (not a tracer inside jit or vmap)."""
    return not isinstance(x, jax.core.Tracer)


def check_last_dim(name: str, x, size: int, what: str) -> None:
    """Raise unless x has shape (..., size)."""
    shape = _shape(x)
    if len(shape) == 0 or shape[-1] != size:
        raise ValueError(f"{name}: expected {what} of shape (..., {size}), got shape {shape}")


def check_range(name: str, x, low: float, high: float) -> None:
    """Raise if concrete values of x fall outside [low, high] (or are not finite)."""
    if not is_concrete(x):
        return
    v = np.asarray(x)
    if v.size and not (np.all(np.isfinite(v)) and v.min() >= low and v.max() <= high):
        raise ValueError(
            f"{name}: values must be finite and in [{low}, {high}], got range [{v.min():.4g}, {v.max():.4g}]"
        )


def check_positive_int(name: str, x) -> int:
    """Raise unless x is a positive integer; return it as int."""
    if isinstance(x, bool) or not isinstance(x, (int, np.integer)) or x <= 0:
        raise ValueError(f"{name}: expected a positive integer, got {x!r}")
    return int(x)
