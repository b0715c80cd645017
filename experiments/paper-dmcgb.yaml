# The paper's appendix distractions (DMC-GB and the Distracting Control Suite): each mode is
# trained and evaluated on the same distraction, as the reference does; HRSSM against DreamerV3,
# 3 seeds (the appendix's count), 500k frames, the paper's networks.
# Modes: color_easy, color_hard (colour presets of body, floor and sky), video_hard (green-screened
# sky and floor replaced by video), camera (camera_changing), distracting_cs (all of them).
# Report: hrssm report sweeps/paper-dmcgb --out reports/paper-dmcgb --at 1e5,2.5e5,5e5
# Cost: 3 tasks x 5 modes x 2 agents x 3 seeds = 90 runs of 500k frames (~125k gradient steps
# each): a GPU protocol (`--set device=cuda`); ~100 h a run on this 2-core CPU.
#
# Media: HRSSM_DMCGB_VIDEOS, a folder of colour clips for video_hard and distracting_cs (DMC-GB's
# `video_hard` set of 100 clips; the Distracting Control Suite used DAVIS 2017 videos). The colour
# modes and camera read no frames.
#
# Run: hrssm sweep --file experiments/paper-dmcgb.yaml --out sweeps/paper-dmcgb
agents: [hrssm, dreamerv3]
tasks: [walker_walk, cheetah_run, cartpole_swingup]
seeds: [0, 1, 2]
distractions: [color_easy, color_hard, video_hard, camera, distracting_cs]
distraction_source: ${HRSSM_DMCGB_VIDEOS}
steps: 5e5
jobs: 1
