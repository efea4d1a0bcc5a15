#!/usr/bin/env bash
# libFuzzer on the readers of untrusted files: ROS 1 bags (and the other recordings open_bag
# tells by content), PCD, world YAML, the platform and odometry YAML, TUM. Builds only earol::io
# and the libraries it needs with clang (ASan + UBSan + coverage) in build-fuzz/, then runs each
# target on its seed corpus (tests/fuzz/corpus/<target>/) for EAROL_FUZZ_SECONDS (default 600).
# A crash leaves its input in build-fuzz/crashes/<target>/ and fails the script: add it to
# tests/fuzz/regressions/<target>/ (tests/io/test_fuzz_inputs.cpp replays it) with the fix.
#   EAROL_FUZZ_SECONDS  per target [s]     EAROL_FUZZ_TARGETS  (default: all five)
#   EAROL_FUZZ_SEED     libFuzzer's -seed (default 0: a new one per run)
#   EAROL_JOBS          build jobs         CXX_FUZZ            (default: clang++-14)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${EAROL_FUZZ_SECONDS:-600}
targets=${EAROL_FUZZ_TARGETS:-bag pcd world_yaml config_yaml tum}
jobs=${EAROL_JOBS:-$(nproc)}
dir=build-fuzz
cmake -S . -B "$dir" -DCMAKE_CXX_COMPILER="${CXX_FUZZ:-clang++-14}" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" -DEAROL_SANITIZE=address,undefined,fuzzer-no-link \
  -DEAROL_SHARED_LIBS=OFF -DEAROL_BUILD_FUZZERS=ON -DEAROL_BUILD_TESTS=OFF -DEAROL_BUILD_APPS=OFF \
  -DEAROL_BUILD_EXAMPLES=OFF -DEAROL_BUILD_BENCHMARKS=OFF >/dev/null
fuzzers=()
for t in $targets; do fuzzers+=("fuzz_$t"); done
cmake --build "$dir" -j "$jobs" --target "${fuzzers[@]}"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
failed=()
for t in $targets; do
  work="$dir/corpus/$t" crashes="$dir/crashes/$t"
  mkdir -p "$work" "$crashes"
  # New inputs go to build-fuzz/corpus/<target>/; the committed seeds stay as they are.
  if ! "$dir/fuzz/fuzz_$t" "$work" "tests/fuzz/corpus/$t" -max_total_time="$seconds" \
       -seed="${EAROL_FUZZ_SEED:-0}" -max_len=65536 -rss_limit_mb=2048 -timeout=20 -artifact_prefix="$crashes/" \
       -print_final_stats=1 > "$dir/fuzz_$t.log" 2>&1; then
    failed+=("$t")
    echo "fuzz: $t FAILED (input in $crashes/, log $dir/fuzz_$t.log):"
    grep -m 5 -E "ERROR|SUMMARY|==[0-9]+==" "$dir/fuzz_$t.log" || tail -n 20 "$dir/fuzz_$t.log"
  else
    echo "fuzz: $t ok, $(grep -m1 -oE 'stat::number_of_executed_units: *[0-9]+' "$dir/fuzz_$t.log" | grep -oE '[0-9]+$') inputs in ${seconds} s"
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: crashes in ${failed[*]}" >&2
  exit 1
fi
