#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer: the libraries and their unit tests (no apps,
# examples or benchmarks) at -O1 without debug info in build-asan/, then those tests. Any
# undefined behaviour stops the test (-fno-sanitize-recover=undefined); memory errors always do.
#   EAROL_JOBS (default: nproc)   EAROL_SANITIZE_DIR (default: build-asan)
# Extra arguments go to ctest (e.g. -R lio).
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${EAROL_SANITIZE_DIR:-build-asan}
jobs=${EAROL_JOBS:-$(nproc)}
cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" \
  -DEAROL_SANITIZE=address,undefined -DEAROL_BUILD_APPS=OFF -DEAROL_BUILD_EXAMPLES=OFF \
  -DEAROL_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$dir" -j "$jobs"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0:detect_stack_use_after_return=0:strict_string_checks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
cd "$dir"
# Left to the plain build: a test labelled `slow_under_sanitizer`, and the ring detector's
# labelled-frame statistics (RingDetectorLabels: > 5 min under ASan, thousands of frames).
ctest --output-on-failure -j "$jobs" -LE slow_under_sanitizer -E '^RingDetectorLabels\.' "$@"
echo "sanitizers: every unit test passed under address,undefined"
