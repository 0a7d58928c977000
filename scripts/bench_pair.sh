#!/bin/bash
# Usage: SNAPS=DIR OUT=DIR ORDER="before after" ROUNDS="1 2 3" scripts/bench_pair.sh, with DIR/snap_before and DIR/snap_after two `git archive` snapshots.
# Alternates `python -m mjx_space.bench --project quick --json` of the code before the plugins (65aefad) and after (HEAD snapshot).
for i in $ROUNDS; do
  for side in $ORDER; do
    (cd $SNAPS/snap_$side && PYTHONPATH=$SNAPS/snap_$side python -m mjx_space.bench --project quick --json) > $OUT/bench_${side}_$i.json 2>/dev/null
    echo "$side $i $(cat $OUT/bench_${side}_$i.json | head -c 400)"
  done
done
