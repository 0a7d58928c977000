"""The camera's speed with eyes at any height against eyes at 1.6 m: `python scripts/render_3d_speed.py [PAIRS]`.

Alternates `bench.bench_render` and `bench.bench_render_3d` (16,384 eyes, 16 x 16, shadows, every core) PAIRS times
(default 15) and prints each pair and the median ratio (3-D over planar), so that a noisy machine's drift cancels.
"""

import statistics
import sys

from mjx_space import devices


def main(pairs: int = 15) -> int:
    devices.use_cpu_cores()
    from mjx_space.bench import bench_render, bench_render_3d

    rows = []
    for _ in range(pairs):
        a, b = bench_render(repeats=5), bench_render_3d(repeats=5)
        rows.append((a, b))
        print(f"planar {a:,.0f}  3-D {b:,.0f} images/s  ratio {b / a:.3f}", flush=True)
    print(
        f"median: planar {statistics.median(a for a, _ in rows):,.0f}, 3-D {statistics.median(b for _, b in rows):,.0f}"
        f" images/s, ratio {statistics.median(b / a for a, b in rows):.3f} ({devices.cpu_info()['model']})"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main(int(sys.argv[1]) if len(sys.argv) > 1 else 15))
