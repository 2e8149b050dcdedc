#!/usr/bin/env bash
# README command 1: set up, then render Blender's default cube scene with VCT from the command line.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
"$ROOT/scripts/setup.sh"
OUT=${1:-$ROOT/out/default_cube_}
"$ROOT/bin/vct-blender" -b --factory-startup -E VCT -o "$OUT" -F PNG -f 1
echo "[vct] rendered ${OUT}0001.png"
