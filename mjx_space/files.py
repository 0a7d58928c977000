"""Files written so that a crash or a full disk leaves the old content or the new, never half; OS errors hidden in other
libraries' errors."""

from __future__ import annotations

import contextlib
import io
import os
import re
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np


def atomic_write(path: Path, data: str | bytes) -> Path:
    """Write a file so that a crash leaves either the old or the new content, never half (a failed write leaves no
    temporary file)."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        with open(tmp, "wb") as f:
            f.write(data.encode() if isinstance(data, str) else data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise
    return path


def npz_bytes(arrays: dict[str, np.ndarray]) -> bytes:
    """The bytes of an .npz file holding arrays."""
    b = io.BytesIO()
    np.savez(b, **arrays)
    return b.getvalue()


def os_error(error: BaseException) -> OSError | None:
    """The operating system's error behind an exception: itself if an OSError, else the errno that tensorstore names in
    its message."""
    if isinstance(error, OSError):
        return error
    found = re.search(r"os_error_code='?(\d+)", str(error))
    if found:
        code = int(found.group(1))
        return OSError(code, os.strerror(code))
    return None


SETTLE_S, SETTLE_MAX_S = 1.0, 10.0  # a failed block's stderr is held until quiet for SETTLE_S, at most SETTLE_MAX_S


class _Held:
    """What a `held_stderr` block wrote to file descriptor 2, and whether to pass it on."""

    def __init__(self) -> None:
        self.chunks: list[bytes] = []
        self.keep = True


@contextlib.contextmanager
def held_stderr() -> Iterator[_Held]:
    """Hold what anything in the process (Python, C++ threads) writes to stderr during the block; pass it on unless
    `.keep` was cleared.

    Orbax's background threads print hundreds of lines when a save fails; a caller that turns the
    failure into one line clears `keep`. Output of a block that succeeds reaches stderr unchanged, after it.
    """
    held = _Held()
    sys.stderr.flush()
    saved = os.dup(2)
    read, write = os.pipe()
    reader = threading.Thread(
        target=lambda: [held.chunks.append(c) for c in iter(lambda: os.read(read, 65536), b"")], daemon=True
    )
    reader.start()
    os.dup2(write, 2)
    os.close(write)
    try:
        yield held
    finally:
        sys.stderr.flush()
        if not held.keep:  # threads of a failed save may still be ending: hold on until they have been quiet a while
            deadline, seen = time.monotonic() + SETTLE_MAX_S, -1
            while time.monotonic() < deadline and len(held.chunks) != seen:
                seen = len(held.chunks)
                time.sleep(SETTLE_S)
        os.dup2(saved, 2)
        os.close(saved)
        reader.join(timeout=5)
        os.close(read)
        if held.keep and held.chunks:
            os.write(2, b"".join(held.chunks))
