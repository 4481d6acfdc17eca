#!/usr/bin/env bash
# Builds the loader fuzz target with clang (libFuzzer + ASan + UBSan) in its own build tree,
# seeds it with the project's generated scenes and runs it for a bounded time.
# Usage: run_fuzzer.sh SOURCE_DIR BUILD_DIR SCENEGEN SECONDS
set -euo pipefail
src=$(realpath "$1") build=$(realpath -m "$2") scenegen=$(realpath "$3") seconds=$4
if ! command -v clang++ > /dev/null; then echo "clang++ not installed (testenv/setup.sh installs clang)"; exit 1; fi
cmake -S "$src" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DHDGLTF_FUZZ=ON -DHDGLTF_BUILD_TESTS=OFF -DHDGLTF_PYTHON=OFF > "$build.configure.log" 2>&1 || { cat "$build.configure.log"; exit 1; }
cmake --build "$build" --target hdgltf_fuzz_loader > "$build.build.log" 2>&1 || { tail -40 "$build.build.log"; exit 1; }
seeds="$build/seeds" findings="$build/findings"
rm -rf "$seeds" "$findings"; mkdir -p "$seeds" "$findings"
for s in demo quad hierarchy subdiv materials; do "$scenegen" "$s" "$seeds/$s.glb"; done
"$scenegen" quad "$seeds/quad.gltf"
# A crash leaves crash-*/leak-*/timeout-*/oom-* files in $findings and a non-zero exit.
cd "$findings"
# Full malloc stacks so the third-party suppressions (lsan.supp) can match.
status=0
ASAN_OPTIONS="fast_unwind_on_malloc=0:${ASAN_OPTIONS:-}" LSAN_OPTIONS="suppressions=$src/tests/fuzz/lsan.supp:${LSAN_OPTIONS:-}" \
"$build/bin/hdgltf_fuzz_loader" "$seeds" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=3072 -max_len=262144 \
  -print_final_stats=1 > "$build/fuzz.log" 2>&1 || status=$?
# A finding: the sanitizer's report (its first lines name the fault and the stacks), else the stats.
if grep -q "^==[0-9]*==ERROR" "$build/fuzz.log"; then sed -n '/^==[0-9]*==ERROR/,/^SUMMARY/p' "$build/fuzz.log" | head -80; fi
tail -12 "$build/fuzz.log"
ls "$findings"
exit "$status"
