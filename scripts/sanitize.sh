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
log="$build/sanitize-ctest.log"
set +e
ctest --test-dir "$build" -j"$jobs" --output-on-failure 2>&1 | tee "$log"
status=${PIPESTATUS[0]}
set -e
if [[ $status -ne 0 ]]; then
  # LeakSanitizer's own tracer can crash at exit when the machine is loaded ("Tracer caught
  # signal 11 ... LeakSanitizer has encountered a fatal error"): a failure of the tool, not a
  # report about the code. Only when every failure is that one are the failed tests rerun, alone.
  failed=$(wc -l < "$build/Testing/Temporary/LastTestsFailed.log")
  tracer=$(grep -c "LeakSanitizer has encountered a fatal error" "$log" || true)
  if [[ $tracer -lt $failed ]]; then
    echo "sanitize: $failed test(s) failed ($tracer of them LeakSanitizer tracer crashes)" >&2
    exit 1
  fi
  echo "sanitize: rerunning $failed test(s) whose LeakSanitizer tracer crashed, one at a time"
  ctest --test-dir "$build" --rerun-failed --output-on-failure
fi
echo "sanitize: all torch-free tests clean under address,undefined"
