#!/usr/bin/env bash
# Builds the libFuzzer harnesses (fuzz/, clang, torch-free) in build-fuzz/ and runs each for
# SECONDS on a copy of its seed corpus (fuzz/corpus/<target>) plus its regression inputs
# (fuzz/regressions/<target>), then prints executions, coverage and crashes per target.
# Crashers land in build-fuzz/runs/<target>/artifacts/; see docs/fuzzing.md.
#
# Usage: scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]   (default 60 s, every target)
#        scripts/fuzz.sh --check     run every committed regression input once (no fuzzing)
#        scripts/fuzz.sh --seeds     regenerate fuzz/corpus/ with the project's own writers
# HRSSM_FUZZ_JOBS (default 1) sets the build's parallelism; everything runs under nice.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build-fuzz"
all_targets=(config_yaml config_set checkpoint npy png media metrics sweep_manifest sweep_spec replay_index)

# Longest input per target: enough for the seeds to grow, short enough to stay fast.
max_len() {
  case "$1" in
    media) echo 32768 ;;
    png) echo 8192 ;;
    *) echo 4096 ;;
  esac
}

# The token dictionary of a target, if it has one (fuzz/dicts/).
dict_args() {
  case "$1" in
    metrics|sweep_manifest|replay_index|checkpoint) echo "-dict=$root/fuzz/dicts/json.dict" ;;
    config_yaml|config_set|sweep_spec) echo "-dict=$root/fuzz/dicts/yaml.dict" ;;
  esac
}

build_targets() {
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
    -DCMAKE_CXX_COMPILER=clang++ -DHRSSM_WITH_TORCH=OFF -DHRSSM_BUILD_TESTS=OFF -DHRSSM_BUILD_BENCH=OFF \
    -DHRSSM_FUZZ=ON >/dev/null
  nice cmake --build "$build" -j"${HRSSM_FUZZ_JOBS:-1}" --target "$@"
}

# Leaks count as findings; UBSan stops at the first report (-fno-sanitize-recover=all).
export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"

case "${1:-}" in
  --seeds)
    build_targets fuzz_make_seeds
    rm -rf "$root/fuzz/corpus"
    "$build/fuzz/fuzz_make_seeds" "$root/fuzz/corpus"
    du -sh "$root/fuzz/corpus"/*
    exit 0 ;;
  --check)
    build_targets hrssm_fuzz
    for t in "${all_targets[@]}"; do
      inputs=("$root/fuzz/regressions/$t"/*)
      [[ -e "${inputs[0]}" ]] || continue
      "$build/fuzz/fuzz_$t" -runs=1 "${inputs[@]}" >/dev/null 2>&1 || { echo "fuzz --check: $t FAILS"; exit 1; }
      echo "fuzz --check: $t: ${#inputs[@]} regression inputs pass"
    done
    exit 0 ;;
esac

seconds=${1:-60}
shift || true
targets=("$@")
[[ ${#targets[@]} -gt 0 ]] || targets=("${all_targets[@]}")
build_targets $(printf 'fuzz_%s ' "${targets[@]}")

printf '%-15s %8s %12s %8s %8s %8s\n' target seconds executions cov ft crashes
for t in "${targets[@]}"; do
  work="$build/runs/$t"
  rm -rf "$work" && mkdir -p "$work/corpus" "$work/artifacts"
  cp -r "$root/fuzz/corpus/$t/." "$work/corpus/"
  [[ -d "$root/fuzz/regressions/$t" ]] && cp -r "$root/fuzz/regressions/$t/." "$work/corpus/"
  # -fork=1 keeps fuzzing after a crash (each crash is saved to artifacts/), so one finding does
  # not hide the next; -ignore_crashes is what makes the fork mode carry on.
  (cd "$work" && nice "$build/fuzz/fuzz_$t" -fork=1 -ignore_crashes=1 -ignore_ooms=1 -ignore_timeouts=1 \
     -max_total_time="$seconds" -max_len="$(max_len "$t")" -timeout=10 -rss_limit_mb=2048 $(dict_args "$t") \
     -artifact_prefix="$work/artifacts/" corpus >"$work/log" 2>&1) || true
  last=$(grep -E '^#[0-9]+' "$work/log" | tail -1)
  execs=$(sed -nE 's/.*exec\/s: [0-9]+.*//;s/^#([0-9]+).*/\1/p' <<<"$last")
  cov=$(sed -nE 's/.* cov: ([0-9]+).*/\1/p' <<<"$last")
  ft=$(sed -nE 's/.* ft: ([0-9]+).*/\1/p' <<<"$last")
  crashes=$(find "$work/artifacts" -type f | wc -l)
  printf '%-15s %8s %12s %8s %8s %8s\n' "$t" "$seconds" "${execs:-?}" "${cov:-?}" "${ft:-?}" "$crashes"
done
echo "fuzz: logs and crashers under $build/runs/<target>/"
