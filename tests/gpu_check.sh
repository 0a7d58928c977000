#!/usr/bin/env bash
# GPU check: smoke, the stage benchmarks and a timed slice of `paper`, as one short table.
#
#   bash tests/gpu_check.sh [PYTHON]      (default: python; OUT=DIR keeps the raw JSON)
#
# Installs nothing (GPU machines here have no network): run it where mjx_space and a CUDA build
# of jax are installed already, e.g. a venv made with `pip install -e ".[gpu]"` and carried over.
# The same code runs unchanged: JAX picks the GPU as its default backend and the sweep shards its
# runs over every GPU of the host. About 3-5 minutes on one H100.
set -euo pipefail
PY=${1:-python}
cd "$(dirname "$0")/.."
OUT=${OUT:-$(mktemp -d)}
mkdir -p "$OUT"

if ! "$PY" -c "import mjx_space" 2>/dev/null; then
  echo "error: mjx_space is not importable with $PY; install it first (pip install -e \".[gpu]\")" >&2
  exit 2
fi
"$PY" -c "import mjx_space, jax; print('jax', jax.__version__, '| backend:', jax.default_backend(), '|', jax.devices())"
if command -v nvidia-smi >/dev/null; then nvidia-smi --query-gpu=name,memory.total --format=csv,noheader; fi

start=$(date +%s)
"$PY" -m mjx_space.sweep --experiment smoke --out "$OUT/smoke" --no-progress > "$OUT/smoke.log"
echo "smoke sweep: ok in $(( $(date +%s) - start )) s (outputs in $OUT/smoke)"
"$PY" -m mjx_space.bench --json > "$OUT/bench.json"
"$PY" -m mjx_space.bench --project paper --json > "$OUT/project.json"

"$PY" - "$OUT" <<'PYEOF'
import json, sys
from pathlib import Path

out = Path(sys.argv[1])
b = json.loads((out / "bench.json").read_text())
p = json.loads((out / "project.json").read_text())
rows = [
    ("platform / devices", f"{b['platform']} x {b['devices']}"),
    ("render 16x16, images/s", f"{b['render_images_per_s']:,}"),
    ("kinematics, states/s", f"{b['kinematics_states_per_s']:,}"),
    (f"training, samples/s ({b['precision']})", f"{b['train_samples_per_s']:,}"),
    ("training, samples/s (float32)", f"{b['train_samples_per_s_float32']:,}"),
    ("D_alpha on 2401 points, ms", f"{b['metric_ms_2401']}"),
    ("paper: one group's data, s", f"{p['seconds']['data']:.1f}"),
    ("paper: one epoch of a group, s", f"{p['seconds']['epoch']:.2f} ({p['train_samples_per_s']:,} samples/s)"),
    ("paper: compile, s", f"{p['seconds']['compile']:.1f}"),
    ("paper sweep projected, min", f"{p['projected_s']['total'] / 60:.1f} ({p['groups']} groups of {p['runs_per_group']})"),
]
w = max(len(k) for k, _ in rows)
for k, v in rows:
    print(f"{k:{w}s}  {v}")
PYEOF
