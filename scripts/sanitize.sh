#!/usr/bin/env bash
# Builds the torch-free layers (common io report sweep render env distract) and their tests with
# AddressSanitizer + UndefinedBehaviorSanitizer in build-asan/ and runs those tests.
# Any sanitizer report fails the run (halt_on_error, -fno-sanitize-recover=all).
# Usage: scripts/sanitize.sh [JOBS]   (about 15 minutes on 2 cores from scratch)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
jobs=${1:-2}
build="$root/build-asan"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHRSSM_WITH_TORCH=OFF -DHRSSM_BUILD_BENCH=OFF \
  -DHRSSM_SANITIZE=address,undefined >/dev/null
cmake --build "$build" -j"$jobs"
# Leak checking stays on; OSMesa and LLVM (Mesa's software rasteriser) keep process-lifetime
# allocations that scripts/lsan-suppressions.txt names.
export ASAN_OPTIONS="halt_on_error=1:detect_stack_use_after_return=1:strict_string_checks=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$root/scripts/lsan-suppressions.txt:print_suppressions=0"
ctest --test-dir "$build" -j"$jobs" --output-on-failure
echo "sanitize: all torch-free tests clean under address,undefined"
