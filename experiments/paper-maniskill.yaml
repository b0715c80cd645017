# The paper's realistic manipulation table: a Panda arm on lift_cube and turn_faucet with photo
# backgrounds (a still image per episode), HRSSM against DreamerV3, 6 seeds, 100k frames, the
# `maniskill` preset (the paper's networks, action repeat 1, 100-step episodes, train ratio 512,
# 4 envs).
# Report: hrssm report sweeps/paper-maniskill --out reports/paper-maniskill --at 1e5
# Cost: 2 tasks x 2 agents x 6 seeds = 24 runs of 100k frames (~50k gradient steps each at train
# ratio 512): ~40 h a run on this 2-core CPU, a GPU protocol (`--set device=cuda`).
#
# Media: HRSSM_PHOTOS, a folder of photos (png or jpg) for the backgrounds (the paper: realistic
# scene images).
#
# Run: hrssm sweep --file experiments/paper-maniskill.yaml --out sweeps/paper-maniskill
agents: [hrssm, dreamerv3]
tasks: [lift_cube, turn_faucet]
seeds: [0, 1, 2, 3, 4, 5]
distractions: [images]
distraction_source: ${HRSSM_PHOTOS}
preset: maniskill
steps: 1e5
jobs: 1
