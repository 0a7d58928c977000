"""How much memory a sweep will need, and how much this process may use: a sweep that cannot fit is refused before it
starts.

A sweep's peak is reached while a group trains: every run's transitions of the group are on the
host at once, with what the programs make of them. The estimate is linear in those transitions'
bytes, `BASE + PER_DATA x data`, its two constants measured with `/usr/bin/time -v` on the
sweeps of docs/sweep.md ("Memory"), where the estimate is set beside each measured peak.
"""

from __future__ import annotations

import resource
from pathlib import Path

from mjx_space.config import Config, ConfigError, motor_count

BASE = 0.86e9  # bytes: Python, JAX, XLA and the compiled programs, next to no data (smoke's peak on the EPYC, 0.857 GB)
PER_DATA = 4.4  # peak bytes per byte of a group's transitions: the four paper sweeps' peaks (5.07-5.21 GB) over smoke's
FLOAT = 4


def data_bytes(cfg: Config) -> int:
    """The bytes of one run's transitions, every mode: two motor states, two images, the truth (positions, bases, yaws,
    turns)."""
    n_motors = motor_count(dict(cfg))
    dim_p = 2 if cfg.arm == "planar" and cfg.lift == 0 and cfg.body is None else 3
    per_transition = (
        2 * n_motors * FLOAT + 2 * cfg.resolution**2 * 3 + 2 * (dim_p + 2 + (cfg.hop_z > 0) + 1 + 1) * FLOAT
    )
    return len(cfg.modes) * cfg.n_rooms * cfg.n_transitions * per_transition


def estimate(cfg: Config, group: int) -> dict[str, float]:
    """The sweep's expected peak resident memory in bytes (`total`), and the transitions of one group it comes from
    (`data`)."""
    data = group * data_bytes(cfg)
    return {"total": BASE + PER_DATA * data, "data": float(data)}


def _cgroup_limit() -> int | None:
    for path in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            text = Path(path).read_text().strip()
        except OSError:
            continue
        if text.isdigit() and int(text) < 1 << 60:
            return int(text)
    return None


def available() -> tuple[int, str]:
    """The bytes this process may use, and where that limit comes from: the machine, a cgroup or RLIMIT_AS."""
    limits = []
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal:"):
                limits.append((int(line.split()[1]) * 1024, "the machine's memory"))
    except OSError:
        pass
    if (cgroup := _cgroup_limit()) is not None:
        limits.append((cgroup, "this cgroup's memory limit"))
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    if soft != resource.RLIM_INFINITY:
        limits.append((soft, "the address-space limit (ulimit -v)"))
    return min(limits) if limits else (1 << 62, "no known limit")


def check(cfg: Config, group: int, sharing: int = 1) -> dict[str, float]:
    """The estimate, or ConfigError in one line when it (times `sharing`, the sweeps that run at once on this machine, a
    study's workers) is over what this process may use."""
    need = estimate(cfg, group)
    limit, where = available()
    if sharing * need["total"] > limit:
        each = f", {sharing} sweeps at once" if sharing > 1 else ""
        raise ConfigError(
            f"this sweep needs about {sharing * need['total'] / 1e9:.1f} GB of memory ({group} runs at a time{each}, "
            f"{need['data'] / 1e9:.2f} GB of transitions each), over {where}, {limit / 1e9:.1f} GB: lower n_rooms, "
            "n_transitions or runs_per_step, or use fewer devices (--cpu-devices)"
            + (" or fewer workers" if sharing > 1 else "")
        )
    return need
