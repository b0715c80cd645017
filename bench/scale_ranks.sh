#!/usr/bin/env bash
# Data-parallel scaling on one machine, the measurement of docs/scaling.md: the same short
# `small`-preset training run with 1 and with 2 ranks (`--nproc`), alternated for ROUNDS rounds,
# each in a fresh logdir. Prints per run the mean frames/s of the log rows after the first
# (metrics.jsonl's `fps`) and the whole run's wall seconds. Needs jq. Run it on a quiet machine.
#
#   bench/scale_ranks.sh ROUNDS [HRSSM_BIN]
set -euo pipefail
if [ $# -lt 1 ]; then
  sed -n '2,7p' "$0" >&2
  exit 2
fi
rounds=$1
bin=${2:-build/hrssm}
[ -x "$bin" ] || { echo "scale_ranks: $bin is not an executable" >&2; exit 2; }
command -v jq > /dev/null || { echo "scale_ranks: needs jq" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "| round | ranks | frames/s | wall s |"
echo "|---|---|---|---|"
for ((r = 1; r <= rounds; r++)); do
  for n in 1 2; do
    logdir="$work/r$r-n$n"
    start=$(date +%s.%N)
    "$bin" train --preset small --agent hrssm --task cartpole_balance --threads 1 --quiet --nproc "$n" \
      --steps 5000 --set run.prefill=250 --set run.log_every=500 --set run.eval_every=1e9 \
      --set run.checkpoint_every=1e9 --set run.tensorboard=false --logdir "$logdir" > /dev/null
    wall=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { print b - a }')
    fps=$(jq -s '[.[] | select(.fps != null) | .fps] | .[1:] | add / length' "$logdir/metrics.jsonl")
    printf '| %d | %d | %.1f | %.0f |\n' "$r" "$n" "$fps" "$wall"
  done
done
