#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine for VCT: Debian packages, then the CMake build of the native
# module and the add-on zip. Idempotent: packages already present are not fetched again.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)

PACKAGES=(
  build-essential cmake pkg-config
  python3 python3-dev python3-numpy python3-scipy python3-pytest python3-skimage python3-openimageio python3-matplotlib
  pybind11-dev libglm-dev libepoxy-dev libegl-dev libegl1 libegl-mesa0 libgl1-mesa-dri libmeshoptimizer-dev
  libimgui-dev libgtest-dev clang libclang-rt-14-dev
  blender xvfb xauth openimageio-tools
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "[vct setup] installing: ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

echo "[vct setup] building native module"
cmake -S "$ROOT" -B "$ROOT/build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$ROOT/build" -j"$(nproc)"
cmake --build "$ROOT/build" --target addon_zip >/dev/null
cmake --build "$ROOT/build" --target extension_zip >/dev/null
# Blender 4.5 LTS as the bpy wheel, in a venv outside the repository (scripts/setup-bpy.sh; the
# native module above is cp311 and imports there too). VCT_SETUP_BPY="4.5.17 5.0.1" for more, or
# VCT_SETUP_BPY= for none.
SETUP_BPY="${VCT_SETUP_BPY-$("$ROOT/scripts/setup-bpy.sh" --list | cut -d' ' -f1)}"
# shellcheck disable=SC2086
[ -z "$SETUP_BPY" ] || "$ROOT/scripts/setup-bpy.sh" $SETUP_BPY
echo "[vct setup] done: build/python/vct_native*.so, build/vct-addon.zip (3.4), build/vct-extension.zip (4.2+)"
