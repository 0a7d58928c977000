"""Files written so that a crash leaves the old content or the new, never half."""

from __future__ import annotations

import io
import os
from pathlib import Path

import numpy as np


def atomic_write(path: Path, data: str | bytes) -> Path:
    """Write a file so that a crash leaves either the old or the new content, never half."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    with open(tmp, "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    return path


def npz_bytes(arrays: dict[str, np.ndarray]) -> bytes:
    """The bytes of an .npz file holding arrays."""
    b = io.BytesIO()
    np.savez(b, **arrays)
    return b.getvalue()
