#!/usr/bin/env bash
# Builds the unit test suite with AddressSanitizer + UndefinedBehaviorSanitizer (the `asan`
# preset's settings: Debug, HDGLTF_SANITIZE=ON) in its own build tree and runs all of it.
# Any sanitizer report fails the run (UBSan does not recover; ASan/LSan exit non-zero).
# Usage: run_unit_asan.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$(realpath "$1") build=$(realpath -m "$2")
cmake -S "$src" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Debug -DHDGLTF_SANITIZE=ON -DHDGLTF_PYTHON=OFF \
  -DHDGLTF_WARNINGS_AS_ERRORS=OFF > "$build.configure.log" 2>&1 || { cat "$build.configure.log"; exit 1; }
cmake --build "$build" --target hdgltf_unit_tests > "$build.build.log" 2>&1 || { tail -40 "$build.build.log"; exit 1; }
# Full malloc stacks so the third-party suppressions can match (libpng/OpenImageIO's
# longjmp path on corrupt PNGs, as for the fuzzer).
export ASAN_OPTIONS="fast_unwind_on_malloc=0:detect_leaks=1:abort_on_error=0:${ASAN_OPTIONS:-}"
export LSAN_OPTIONS="suppressions=$src/tests/fuzz/lsan.supp:${LSAN_OPTIONS:-}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:${UBSAN_OPTIONS:-}"
cd "$build"
"$build/bin/hdgltf_unit_tests" --gtest_brief=1
