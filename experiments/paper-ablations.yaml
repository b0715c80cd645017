# The paper's ablations under natural-video distraction: HRSSM, without the masking branch
# (hrssm-nomask) and without the bisimulation objective (hrssm-nobisim), 3 seeds (the paper's
# count), 500k frames, the paper's networks.
# Report: hrssm report sweeps/paper-ablations --out reports/paper-ablations --baseline hrssm --at 1e5,2.5e5,5e5
# Cost: 3 tasks x 3 agents x 3 seeds = 27 runs of 500k frames (~125k gradient steps each): a GPU
# protocol (`--set device=cuda`); ~100 h a run on this 2-core CPU.
#
# Media: HRSSM_TRAIN_VIDEOS, natural-video clips as in paper-distracted-dmc.yaml.
#
# Run: hrssm sweep --file experiments/paper-ablations.yaml --out sweeps/paper-ablations
agents: [hrssm, hrssm-nomask, hrssm-nobisim]
tasks: [cartpole_swingup, reacher_easy, walker_walk]
seeds: [0, 1, 2]
distractions: [video]
distraction_source: ${HRSSM_TRAIN_VIDEOS}
steps: 5e5
jobs: 1
