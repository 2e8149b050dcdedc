#!/usr/bin/env bash
# README command 2: set up, then run the whole test suite (GoogleTest via ctest, then pytest:
# native module on the real GL context, Blender in background and under Xvfb, Cycles cross-check).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
"$ROOT/scripts/setup.sh"
cd "$ROOT"
ctest --test-dir build --output-on-failure
/usr/bin/python3 -m pytest -ra "$@" tests
