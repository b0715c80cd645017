#!/usr/bin/env bash
# Two (or more) bench_train_step binaries against each other, the way docs/performance.md measures
# a change: the binaries alternated in rounds, every case in its own process (peak RSS is per
# process), 2 threads. It signals no process but the benches it starts itself: on a shared machine
# other work makes the timings noisy, so run it on a quiet one and read the spread it prints.
#
#   bench/ab_train_step.sh ROUNDS BIN_A BIN_B [BIN...]
#
# Cases: paper hrssm and dreamerv3 (2 timed steps), and the reference small sizes at 8x32 and
# 16x64 (3 timed steps). Prints one JSON line per run to stderr and, at the end, a table of
# s/step and peak RSS per case and binary (median and spread over the rounds). CASES="small-8x32 ..." and
# AGENTS="hrssm" narrow the cases (default: all of them).
set -euo pipefail
if [ $# -lt 3 ]; then
  sed -n '2,12p' "$0" >&2
  exit 2
fi
rounds=$1
shift
for b in "$@"; do
  [ -x "$b" ] || { echo "ab_train_step: $b is not an executable" >&2; exit 2; }
done
small="dyn_stoch=16;dyn_discrete=16;dyn_deter=256;dyn_hidden=256;units=256;cnn_depth=16"
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for ((r = 1; r <= rounds; r++)); do
  for b in "$@"; do
    for agent in ${AGENTS:-hrssm dreamerv3}; do
      for case in ${CASES:-paper small-8x32 small-16x64}; do
        case $case in
          paper) line=$("$b" 2 paper 2 cpu "$agent") ;;
          small-8x32) line=$("$b" 3 paper 2 cpu "$agent" "$small;batch_size=8;batch_length=32") ;;
          small-16x64) line=$("$b" 3 paper 2 cpu "$agent" "$small;batch_size=16;batch_length=64") ;;
          *) echo "ab_train_step: unknown case $case (paper, small-8x32, small-16x64)" >&2; exit 2 ;;
        esac
        echo "$line" >&2
        printf '%s\t%s\t%s\n' "$b" "$case" "$line" >> "$out"
      done
    done
  done
done
python3 - "$out" <<'PY'
import collections, json, statistics, sys
runs = collections.defaultdict(list)
order = []
for row in open(sys.argv[1]):
    binary, case, line = row.rstrip('\n').split('\t')
    j = json.loads(line)
    key = (case, j['agent'], binary)
    if key not in runs: order.append(key)
    runs[key].append((j['total_s_per_step'], j['peak_rss_mib']))
def spread(v, fmt):
    # median (min-max) over the rounds: on a shared machine the spread is part of the result
    lo, hi = min(v), max(v)
    med = statistics.median(v)
    return fmt % lo if lo == hi else (fmt % med) + ' (' + (fmt % lo) + '-' + (fmt % hi) + ')'
print('| case | agent | binary | s/step | peak RSS MiB |')
print('|---|---|---|---|---|')
for key in sorted(order, key=lambda k: (k[0], k[1], order.index(k))):
    v = runs[key]
    print('| %s | %s | %s | %s | %s |' % (key[0], key[1], key[2], spread([s for s, _ in v], '%.2f'),
                                       spread([m for _, m in v], '%.0f')))
PY
