#!/usr/bin/env bash
# Sanitizers and fuzzing (issue 10), run by scripts/setup-and-test.sh after the main suite:
#   1. build-sanitize/: every target with clang, AddressSanitizer + UndefinedBehaviorSanitizer
#      (-DVCT_SANITIZE=ON); the GoogleTest suite and the native-module tests (tests/module, on
#      llvmpipe) run against it;
#   2. the snapshot loader's libFuzzer target (-DVCT_FUZZ=ON) runs VCT_FUZZ_SECONDS (default 60)
#      on a seed corpus of real snapshots (tests/module/make_fuzz_corpus.py writes them).
# Any sanitizer report or fuzzer crash fails the run. Needs clang and libclang-rt-14-dev
# (scripts/setup.sh installs them).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
B="$ROOT/build-sanitize"
CC=clang CXX=clang++ cmake -S "$ROOT" -B "$B" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVCT_SANITIZE=ON -DVCT_FUZZ=ON \
  -DPython3_EXECUTABLE=/usr/bin/python3 >/dev/null
cmake --build "$B" -j"$(nproc)" --target vct_unit_tests vct_native vct_fuzz_scene_io
export ASAN_OPTIONS="detect_leaks=0:abort_on_error=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
ctest --test-dir "$B" --output-on-failure
# The Python interpreter is not instrumented: the ASan runtime must come first.
ASAN_RT=$(clang++ -print-file-name=libclang_rt.asan-x86_64.so)
LD_PRELOAD="$ASAN_RT" VCT_NATIVE_PATH="$B/python" /usr/bin/python3 -m pytest -q -p no:cacheprovider tests/module
CORPUS=$(mktemp -d)
VCT_NATIVE_PATH="$ROOT/build/python" /usr/bin/python3 tests/module/make_fuzz_corpus.py "$CORPUS"
"$B/vct_fuzz_scene_io" -max_total_time="${VCT_FUZZ_SECONDS:-60}" -rss_limit_mb=2048 -timeout=10 \
  -print_final_stats=1 "$CORPUS"
