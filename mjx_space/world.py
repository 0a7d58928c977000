"""`python -m mjx_space.world`: pictures of a room and of what the agent sees in the three modes."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import jax
import numpy as np

from mjx_space.camera import render_view
from mjx_space.config import MODES, TEXTURES
from mjx_space.devices import use_cpu_cores
from mjx_space.explore import explore
from mjx_space.files import atomic_write
from mjx_space.room import HALF_SIZE, room_to_mjcf


def overview(room, resolution: int = 256) -> np.ndarray:
    """A wide view from above a corner of the room, through the same ray caster (uint8 RGB)."""
    eye = (-HALF_SIZE + 0.3, -HALF_SIZE + 0.3, 5.5)
    return np.asarray(render_view(room, eye, (0.6, 0.6, 0.0), resolution=resolution, fovy_deg=68.0))


def save_pictures(out: Path, seed: int = 0, n_pairs: int = 4, textures: str = "reference") -> list[Path]:
    """Write overview.png, sensations.png and room.xml (the room for MuJoCo) into out."""
    import io

    from matplotlib.figure import Figure
    from matplotlib.image import imsave

    out.mkdir(parents=True, exist_ok=True)
    rooms, data = explore(jax.random.key(seed), n_rooms=1, n_transitions=n_pairs, textures=textures)
    room = jax.tree.map(lambda x: x[0], rooms)
    written = []

    buf = io.BytesIO()
    imsave(buf, overview(room), format="png")
    written.append(atomic_write(out / "overview.png", buf.getvalue()))

    fig = Figure(figsize=(2 * n_pairs * 1.3, len(MODES) * 1.55))  # no pyplot: the caller's backend is left alone
    axes = fig.subplots(len(MODES), 2 * n_pairs)
    for row, mode in enumerate(MODES):
        for j in range(n_pairs):
            for k, (s, p, b) in enumerate(
                [(data.s_t, data.p_t, data.base_t), (data.s_tp1, data.p_tp1, data.base_tp1)]
            ):
                ax = axes[row, 2 * j + k]
                ax.imshow(np.asarray(s[row, j]).reshape(16, 16, 3), interpolation="nearest")
                ax.set_xticks([])
                ax.set_yticks([])
                eye = np.asarray(p[row, j] + b[row, j])
                ax.set_title(f"{'t' if k == 0 else 't+1'} ({eye[0]:+.1f},{eye[1]:+.1f})", fontsize=6)
            axes[row, 2 * j].set_ylabel(mode if j == 0 else "", fontsize=8)
    fig.suptitle("What the agent sees (16 x 16): pairs s_t, s_t+1; eye position in the title", fontsize=8)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, dpi=150, format="png")
    written.append(atomic_write(out / "sensations.png", buf.getvalue()))

    written.append(atomic_write(out / "room.xml", room_to_mjcf(room)))
    return written


def main(argv: list[str] | None = None) -> int:
    """Command line entry point."""
    parser = argparse.ArgumentParser(prog="python -m mjx_space.world", description=__doc__)
    parser.add_argument("--out", type=Path, default=Path("out/world"), help="output folder")
    parser.add_argument("--seed", type=int, default=0, help="PRNG seed of the room and the moves")
    parser.add_argument("--textures", choices=TEXTURES, default="reference", help="the look of floor and walls")
    args = parser.parse_args(argv)
    use_cpu_cores()
    for path in save_pictures(args.out, args.seed, textures=args.textures):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
