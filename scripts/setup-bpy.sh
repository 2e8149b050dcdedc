#!/usr/bin/env bash
# Blender as a Python module: one venv per supported bpy wheel (PyPI), outside the repository.
#
#   scripts/setup-bpy.sh [VERSION ...]      default: $VCT_BPY_VERSIONS, else the supported ones
#   scripts/setup-bpy.sh --list             print the supported versions (newest 4.5 LTS first)
#
# Each venv is ${VCT_CACHE:-$HOME/.cache/vct}/bpy-VERSION, made with /usr/bin/python3 -m venv (the
# wheels of 4.2-5.0 are cp311, the ABI of Debian's Python 3.11 that the native module is built for)
# with bpy==VERSION pinned, plus the numpy the wheel's metadata asks for and pytest. A venv whose
# bpy already imports at the right version is left alone; pip keeps the wheel in its cache, so
# re-creating one downloads nothing.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
CACHE="${VCT_CACHE:-$HOME/.cache/vct}"
# The supported wheels: the newest 4.5 LTS and the newest 5.x (both cp311).
DEFAULT_VERSIONS="4.5.17 5.0.1"
if [ "${1:-}" = "--list" ]; then echo "$DEFAULT_VERSIONS"; exit 0; fi
VERSIONS=("$@")
((${#VERSIONS[@]})) || read -r -a VERSIONS <<<"${VCT_BPY_VERSIONS:-$DEFAULT_VERSIONS}"

if ! /usr/bin/python3 -c 'import venv, ensurepip' 2>/dev/null; then
  echo "[vct setup-bpy] installing python3-venv"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends python3-venv
fi

# pytest inside Blender (tests/blender/inside) at the version of the outer runner's, so that
# both Blenders run the same pytest.
PYTEST_SPEC=pytest
host_pytest=$(/usr/bin/python3 -c 'import pytest; print(pytest.__version__)' 2>/dev/null || true)
[ -z "$host_pytest" ] || PYTEST_SPEC="pytest==$host_pytest"

mkdir -p "$CACHE"
for v in "${VERSIONS[@]}"; do
  venv="$CACHE/bpy-$v"
  if [ -x "$venv/bin/python" ] && "$venv/bin/python" - "$v" "${host_pytest:-$("$venv/bin/python" -c 'import importlib.metadata as m; print(m.version("pytest"))' 2>/dev/null)}" <<'PY' 2>/dev/null
import sys, importlib.metadata as m
sys.exit(m.version("bpy") != sys.argv[1] or m.version("pytest") != sys.argv[2])
PY
  then
    echo "[vct setup-bpy] bpy $v: $venv (already installed)"
    continue
  fi
  echo "[vct setup-bpy] bpy $v: installing into $venv"
  [ -x "$venv/bin/python" ] || /usr/bin/python3 -m venv "$venv"
  # bpy pulls numpy (and its other requirements) from its metadata.
  "$venv/bin/python" -m pip install -q --disable-pip-version-check "bpy==$v" "$PYTEST_SPEC"
  "$venv/bin/python" -c "import bpy, sys; print('[vct setup-bpy] bpy', bpy.app.version_string, 'on Python', sys.version.split()[0])"
done
