# The paper's main table: DMC with natural-video backgrounds ("distraction setting", Kinetics
# `driving_car` clips, grey), HRSSM against DreamerV3, 6 seeds, 500k frames, the paper's networks
# (the config defaults: no preset), evaluated along the way every 10k frames.
# Report the paper's 100k / 250k / 500k bars with:
#   hrssm report sweeps/paper-distracted-dmc --out reports/paper-distracted-dmc --at 1e5,2.5e5,5e5
# Cost: 6 tasks x 2 agents x 6 seeds = 72 runs of 500k frames (250k agent steps at action
# repeat 2, ~125k gradient steps at train ratio 512). At the paper-size step of this 2-core CPU
# (~3 s) a run takes ~100 h: this protocol is for GPUs (`--set device=cuda`).
#
# Media, named by role:
#   HRSSM_TRAIN_VIDEOS  natural-video clips for the backgrounds, training and evaluation (the
#                       paper: Kinetics-400 videos of the class `driving_car`)
#   HRSSM_EVAL_VIDEOS   clips of another category, for the final "video category changing"
#                       evaluation (the paper's appendix table)
#
# Run: hrssm sweep --file experiments/paper-distracted-dmc.yaml --out sweeps/paper-distracted-dmc
agents: [hrssm, dreamerv3]
tasks: [walker_stand, walker_walk, walker_run, cheetah_run, cartpole_swingup, reacher_easy]
seeds: [0, 1, 2, 3, 4, 5]
distractions: [video]
distraction_source: ${HRSSM_TRAIN_VIDEOS}
steps: 5e5
jobs: 1
evals:
  - {name: video, distraction: video, episodes: 10}
  - {name: video-category-changing, distraction: video, source: "${HRSSM_EVAL_VIDEOS}", episodes: 10}
