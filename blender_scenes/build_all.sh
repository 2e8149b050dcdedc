#!/usr/bin/env bash
# Build every scene of blender_scenes/ into OUTDIR/NAME.blend.
#   blender_scenes/build_all.sh OUTDIR [NAME ...]      (default: all scenes)
# Environment: BLENDER (default: blender on PATH).
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
BLENDER="${BLENDER:-blender}"
if [ $# -lt 1 ]; then
    echo "usage: $0 OUTDIR [NAME ...]" >&2
    exit 2
fi
OUT="$1"; shift
mkdir -p "$OUT"
if [ $# -gt 0 ]; then
    NAMES=("$@")
else
    NAMES=(cornell_spot cornell_area cornell_point cornell_sun atrium plane_spot box_on_plane materials)
fi
status=0
for name in "${NAMES[@]}"; do
    log="$OUT/$name.log"
    if "$BLENDER" -b --factory-startup --python-exit-code 1 --python "$HERE/$name.py" -- --out "$OUT/$name.blend" >"$log" 2>&1 \
            && grep -q '^SCENE_SAVED' "$log" && ! grep -q '^Error' "$log"; then
        grep '^SCENE_SAVED' "$log"
    else
        echo "FAILED: $name (log: $log)" >&2
        tail -20 "$log" >&2
        status=1
    fi
done
exit $status
