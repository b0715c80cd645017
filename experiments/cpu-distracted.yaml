# HRSSM against DreamerV3 under natural-video distraction, at the scale of one 2-core CPU.
#
# What it reproduces: the paper's main comparison (HRSSM vs DreamerV3 on DMC with natural-video
# backgrounds, grey as in the paper), shrunk to the `small` preset and 100k frames, with backgrounds
# at evaluation that the agent never saw in training (same kind of video, other clips).
# Cost: 2 tasks x 2 agents x 5 seeds = 20 runs of 100k frames (25k agent steps, ~12.5k gradient
# steps). On 2 cores with `--jobs 2 --threads 1`, a run takes 70-120 min, so ~15-20 h in all; on
# one GPU well under 1 h a run.
#
# Media, named by role (export both before the sweep):
#   HRSSM_TRAIN_VIDEOS  a folder of natural-video clips for training backgrounds
#   HRSSM_EVAL_VIDEOS   a folder of other clips, for evaluation only (unseen backgrounds)
# The committed runs (docs/experiments/cpu-distracted/) trained on 7 natural clips and evaluated
# on 3 others; any folder of mp4 clips works, e.g. Kinetics-400 `driving_car` videos as in DBC and
# the paper, split by clip into the two folders.
#
# Run:   hrssm sweep --file experiments/cpu-distracted.yaml --out sweeps/cpu-distracted
# Report: hrssm report sweeps/cpu-distracted --out reports/cpu-distracted --at 1e5
# Rerunning the sweep resumes unfinished runs and runs every evaluation that has no JSON yet.
#
# The second task was picked by a 1-seed pilot of both agents on reacher_easy, walker_stand,
# finger_spin and cheetah_run (experiments/cpu-pilot.yaml): the first where `small` clearly learns
# within 100k frames. reacher_easy did not, walker_stand did (docs/experiments/cpu-pilot/), and
# was added here before any of its seeds ran.
agents: [hrssm, dreamerv3]
tasks: [cartpole_swingup, walker_stand]
seeds: [0, 1, 2, 3, 4]
distractions: [video]
distraction_source: ${HRSSM_TRAIN_VIDEOS}
eval_source: ${HRSSM_EVAL_VIDEOS}
preset: small
steps: 1e5
jobs: 2
threads: 1
# After training, each final checkpoint is evaluated with 10 episodes on: the training distraction
# with the unseen clips, no distraction, and DMC-GB's color_hard and video_hard (zero-shot
# generalisation, as in the paper's appendix); video_hard plays the unseen clips in colour.
evals:
  - {name: video-unseen, distraction: video, source: "${HRSSM_EVAL_VIDEOS}", episodes: 10}
  - {name: none, distraction: none, episodes: 10}
  - {name: color_hard, distraction: color_hard, episodes: 10}
  - {name: video_hard, distraction: video_hard, source: "${HRSSM_EVAL_VIDEOS}", episodes: 10}
