#!/usr/bin/env bash
# The background test suite (tests/blender, tests/cycles) on bpy wheels: registration, export,
# stills, radiometry and the direct-light Cycles cross-check against that version's own Cycles.
#
#   scripts/test-bpy.sh [VERSION ...] [-- PYTEST_ARGS]     default: every supported wheel
#
# Sets up each wheel's venv first (scripts/setup-bpy.sh; cached, a second run downloads nothing).
# Needs the native module built (scripts/setup.sh). GUI tests are skipped on wheels (no windows),
# and so are the full-GI comparisons until tests/cycles/references/<version>/ holds references.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
VERSIONS=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do VERSIONS+=("$1"); shift; done
[ "${1:-}" != "--" ] || shift
if ((${#VERSIONS[@]} == 0)); then
  read -r -a VERSIONS <<<"$("$ROOT/scripts/setup-bpy.sh" --list)"
fi
"$ROOT/scripts/setup-bpy.sh" "${VERSIONS[@]}"
cd "$ROOT"
rc=0
for v in "${VERSIONS[@]}"; do
  echo "[vct test-bpy] bpy $v: background suite"
  VCT_BLENDER="$v" /usr/bin/python3 -m pytest -ra "$@" tests/blender tests/cycles || rc=$?
done
exit $rc
