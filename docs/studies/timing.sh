# The study runner against the sweeps alone, and --dask (2 workers of one device) against the local runner (1 and 2 devices), in one sitting:
#   bash docs/studies/timing.sh > docs/studies/timing.log
set -e
cd "$(dirname "$0")/../.."
T=${TMPDIR:-/tmp}/study_timing; rm -rf $T; mkdir -p $T
lscpu | grep "Model name"
for rep in 1 2; do
  for kind in sweep study; do
    rm -rf $T/$kind
    s=$(date +%s.%N)
    if [ $kind = sweep ]; then
      python -m mjx_space.sweep --config docs/studies/timing.yaml --experiment timing --out $T/sweep/default --no-progress > /dev/null 2>&1
      python -m mjx_space.sweep --config docs/studies/timing.yaml --experiment timing --set dim_h=4 --out $T/sweep/h4 --no-progress > /dev/null 2>&1
    else
      python -m mjx_space.study timing --config docs/studies/timing.yaml --out $T/study --no-progress > /dev/null 2>&1
    fi
    e=$(date +%s.%N); echo "rep $rep: two sweeps alone vs the study (2 devices): $kind $(echo "$e - $s" | bc) s"
  done
  for kind in local1 dask2 local2; do
    rm -rf $T/$kind
    s=$(date +%s.%N)
    case $kind in
      local1) python -m mjx_space.study timing --config docs/studies/timing.yaml --out $T/$kind --cpu-devices 1 --no-progress > /dev/null 2>&1;;
      local2) python -m mjx_space.study timing --config docs/studies/timing.yaml --out $T/$kind --cpu-devices 2 --no-progress > /dev/null 2>&1;;
      dask2) python -m mjx_space.study timing --config docs/studies/timing.yaml --out $T/$kind --dask > /dev/null 2>&1;;
    esac
    e=$(date +%s.%N); echo "rep $rep: $kind $(echo "$e - $s" | bc) s"
  done
done
python - <<'PY'
import json
a = [json.load(open(f"${TMPDIR:-/tmp}/study_timing/{k}/default/results.json"))["runs"] for k in ("local1", "dask2")]
print("dask2 == local1 bit for bit:", [r["D0"] for r in a[0]] == [r["D0"] for r in a[1]])
PY
