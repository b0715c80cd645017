#!/usr/bin/env bash
# Crash-anywhere resume test: a debug training run is SIGKILLed at KILLS random moments (env
# stepping, gradient steps, evaluations, checkpoint and replay writes all happen in that window)
# and resumed each time with the same command; then it runs to the end.
#
# Checked after every kill, by `hrssm debug run-state` (which loads the checkpoint and the replay
# it names exactly as a resume does, and fails if the replay holds another number of steps than
# the checkpoint recorded):
#   - the checkpoint and replay load, and the counters never go back;
#   - the next resume starts at exactly those counters ("resuming at F frames, G gradient steps,
#     R replay steps" in its log);
# and at the end: the run completes (exit 0) with the frames and gradient steps of an
# uninterrupted run of the same command, and no temporary file is left behind.
#
# usage: scripts/chaos.sh [--kills N] [--bin PATH] [--steps FRAMES] [--seed S] [--keep DIR]
# Prints "chaos: N/N resumes, nothing lost" and exits 0, or names what failed and exits 1.
set -euo pipefail

kills=20
bin="$(dirname "$0")/../build/hrssm"
steps=3000
seed=1
keep=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --kills) kills="$2"; shift 2 ;;
    --bin) bin="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --keep) keep="$2"; shift 2 ;;
    -h|--help) sed -n '2,17p' "$0"; exit 0 ;;
    *) echo "chaos: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[[ -x "$bin" ]] || { echo "chaos: no hrssm program at '$bin' (build first or pass --bin)" >&2; exit 2; }

work="${keep:-$(mktemp -d /tmp/hrssm-chaos.XXXXXX)}"
mkdir -p "$work"
[[ -n "$keep" ]] || trap 'rm -rf "$work"' EXIT
RANDOM=$seed

# Checkpoints every 100 frames so that kills land around many checkpoint and replay writes.
train_args=(train --agent hrssm --preset debug --task cartpole_balance --threads 1 --steps "$steps"
            --set run.checkpoint_every=100 --set run.eval_every=500 --set run.log_every=100)

json_int() {  # json_int KEY JSON: the integer value of "KEY" in a one-line JSON object
  sed -n "s/.*\"$1\":\([0-9-]*\).*/\1/p" <<<"$2"
}
fail() { echo "chaos: FAILED: $*" >&2; exit 1; }

echo "chaos: uninterrupted reference run ($steps frames)"
t0=$(date +%s%N)
"$bin" "${train_args[@]}" --logdir "$work/reference" > "$work/reference.log" 2>&1 ||
  fail "the reference run failed: $(tail -3 "$work/reference.log")"
run_ms=$(( ($(date +%s%N) - t0) / 1000000 ))
reference=$("$bin" debug run-state --logdir "$work/reference")
ref_frames=$(json_int frames "$reference")
ref_grad=$(json_int gradient_steps "$reference")
echo "chaos: reference: $ref_frames frames, $ref_grad gradient steps, $run_ms ms per run"

run="$work/chaos"
prev_frames=0 prev_grad=0 prev_replay=0 resumes=0 with_temp=0 before_first=0
for ((k = 1; k <= kills; k++)); do
  # A moment uniform in [0.3 s, 0.3 s + min(2 s + 2 runs / kills, half a run)]: past the start-up
  # (about 1-2 s) the kills together span most of a run, landing in env steps, gradient steps,
  # evaluations and checkpoint writes; some fall in the start-up itself. (The cap keeps a short
  # run with few kills from finishing before the first one.)
  window_ms=$(( 2000 + 2 * run_ms / kills ))
  (( window_ms <= run_ms / 2 )) || window_ms=$(( run_ms / 2 ))
  delay_ms=$(( 300 + (RANDOM * 32768 + RANDOM) % window_ms ))
  delay=$(printf '%d.%03d' $((delay_ms / 1000)) $((delay_ms % 1000)))
  log="$work/run-$k.log"
  set +e
  # (In a subshell whose stderr is dropped: bash reports every process killed by a signal.)
  (timeout -s KILL "$delay" "$bin" "${train_args[@]}" --logdir "$run" > "$log" 2>&1; exit $?) 2>/dev/null
  code=$?
  set -e
  # timeout returns as soon as the signal is sent; the killed process may still be exiting and
  # hold the logdir's lock for a moment (a resume would rightly refuse the logdir). Wait for it.
  [[ ! -f "$run/train.lock" ]] || flock -w 30 "$run/train.lock" true
  [[ $code -eq 0 || $code -eq 137 ]] || fail "kill $k: the run exited $code before the kill: $(tail -3 "$log")"
  # A resume that got past its start-up must have started at the last checkpoint's counters.
  if [[ $prev_frames -gt 0 ]] && grep -q "resuming at" "$log"; then
    grep -q "resuming at $prev_frames frames, $prev_grad gradient steps, $prev_replay replay steps" "$log" ||
      fail "kill $k: the resume did not start at $prev_frames frames, $prev_grad gradient steps, $prev_replay replay steps: $(grep resuming "$log")"
  fi
  if [[ $code -eq 0 ]]; then
    echo "chaos: kill $k: the run had finished before ${delay}s"
    kills=$((k - 1))
    prev_frames=$ref_frames prev_grad=$ref_grad prev_replay=$(json_int replay_steps "$("$bin" debug run-state --logdir "$run")")
    break
  fi
  if [[ ! -f "$run/checkpoint.pt" ]]; then
    before_first=$((before_first + 1))
    echo "chaos: kill $k at ${delay}s: before the first checkpoint"
    continue
  fi
  state=$("$bin" debug run-state --logdir "$run" 2>"$work/state-$k.err") ||
    fail "kill $k at ${delay}s: checkpoint or replay does not load: $(cat "$work/state-$k.err")"
  frames=$(json_int frames "$state")
  grad=$(json_int gradient_steps "$state")
  replay=$(json_int replay_steps "$state")
  [[ $frames -ge $prev_frames && $grad -ge $prev_grad ]] ||
    fail "kill $k: counters went back: $prev_frames -> $frames frames, $prev_grad -> $grad gradient steps"
  grep -q '"temp_files":\[\]' <<<"$state" || with_temp=$((with_temp + 1))
  echo "chaos: kill $k at ${delay}s: checkpoint at $frames frames, $grad gradient steps, $replay replay steps"
  prev_frames=$frames prev_grad=$grad prev_replay=$replay
  resumes=$((resumes + 1))
done

log="$work/final.log"
"$bin" "${train_args[@]}" --logdir "$run" > "$log" 2>&1 || fail "the final resume failed: $(tail -3 "$log")"
[[ $prev_frames -eq 0 ]] || grep -q "resuming at $prev_frames frames, $prev_grad gradient steps, $prev_replay replay steps" "$log" ||
  fail "the final resume did not start at $prev_frames frames, $prev_grad gradient steps"
final=$("$bin" debug run-state --logdir "$run") || fail "the finished run does not load"
[[ $(json_int frames "$final") -eq $ref_frames ]] || fail "final frames $(json_int frames "$final") != $ref_frames"
[[ $(json_int gradient_steps "$final") -eq $ref_grad ]] ||
  fail "final gradient steps $(json_int gradient_steps "$final") != $ref_grad of the uninterrupted run"
grep -q '"temp_files":\[\]' <<<"$final" || fail "temporary files left: $final"

echo "chaos: $kills kills ($resumes after a checkpoint, $before_first before the first; $with_temp left a hidden temporary, removed by the resume)"
echo "chaos: $kills/$kills resumes, nothing lost"
