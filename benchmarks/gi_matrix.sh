#!/usr/bin/env bash
# Per-pass GPU timings and voxel memory of the GI pipeline over emittance modes and rasterization
# modes, replaying exported snapshots with vct_bench (docs/performance.md).
#   benchmarks/gi_matrix.sh BENCH_BINARY OUT.jsonl SNAPSHOT:WIDTHxHEIGHT:VOXELS...
set -euo pipefail
bench=$1; out=$2; shift 2
: >"$out"
for spec in "$@"; do
  IFS=: read -r snap size voxels <<<"$spec"
  w=${size%x*}; h=${size#*x}
  for mode in ldr chdr hdr; do
    for raster in off software hardware; do
      for bounces in 1 3; do
        line=$("$bench" "$snap" --width "$w" --height "$h" --frames "${FRAMES:-3}" --voxels "$voxels" \
                 --mode "$mode" --raster "$raster" --bounces "$bounces" | tr -d '\n')
        echo "{\"scene\": \"$(basename "$snap" .vctb)\", \"mode\": \"$mode\", \"raster\": \"$raster\", \"bounces\": $bounces, \"result\": $line}" >>"$out"
      done
    done
  done
  line=$("$bench" "$snap" --width "$w" --height "$h" --frames "${FRAMES:-3}" --gi 0 | tr -d '\n')
  echo "{\"scene\": \"$(basename "$snap" .vctb)\", \"mode\": \"gi-off\", \"raster\": \"-\", \"bounces\": 0, \"result\": $line}" >>"$out"
done
