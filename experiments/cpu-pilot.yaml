# The pilot that picks cpu-distracted.yaml's second task: 1 seed of both agents, `small` preset,
# 100k frames, natural-video backgrounds as in cpu-distracted.yaml, on the four candidates.
# The pick is the first task in this list on which both agents' eval return rises clearly above
# its first eval (the untrained actor) within 100k frames; it is then added to
# cpu-distracted.yaml's tasks before any of its seeds run there.
# Cost: 8 runs of 100k frames: ~6-8 h on 2 cores with `--jobs 2 --threads 1`.
# Media: HRSSM_TRAIN_VIDEOS and HRSSM_EVAL_VIDEOS as in cpu-distracted.yaml.
#
# Run:    hrssm sweep --file experiments/cpu-pilot.yaml --out sweeps/cpu-pilot
# Report: hrssm report sweeps/cpu-pilot --out reports/cpu-pilot --at 1e5
agents: [hrssm, dreamerv3]
tasks: [reacher_easy, walker_stand, finger_spin, cheetah_run]
seeds: [0]
distractions: [video]
distraction_source: ${HRSSM_TRAIN_VIDEOS}
eval_source: ${HRSSM_EVAL_VIDEOS}
preset: small
steps: 1e5
jobs: 2
threads: 1
