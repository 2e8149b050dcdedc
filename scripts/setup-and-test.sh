#!/usr/bin/env bash
# README command 2: set up, then run the whole test suite (GoogleTest via ctest, then pytest:
# native module on the real GL context, Blender 3.4 in background and under Xvfb, Cycles
# cross-check), then the background suite on the newest 4.5 LTS bpy wheel (scripts/test-bpy.sh;
# VCT_CI_BPY="4.5.17 5.0.1" for more, VCT_CI_BPY= for none), then the sanitizer build and the
# snapshot loader's fuzzer (scripts/sanitize-and-fuzz.sh; VCT_CI_SANITIZE=0 skips it).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
"$ROOT/scripts/setup.sh"
cd "$ROOT"
ctest --test-dir build --output-on-failure
/usr/bin/python3 -m pytest -ra "$@" tests
CI_BPY="${VCT_CI_BPY-$("$ROOT/scripts/setup-bpy.sh" --list | cut -d' ' -f1)}"
if [ -n "$CI_BPY" ]; then
  # shellcheck disable=SC2086
  "$ROOT/scripts/test-bpy.sh" $CI_BPY -- "$@"
fi
if [ "${VCT_CI_SANITIZE-1}" != 0 ]; then
  "$ROOT/scripts/sanitize-and-fuzz.sh"
fi
