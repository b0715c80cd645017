agents: [dreamer, hrssm]
tasks: cartpole_swingup
seeds: [0, 1]
distractions: none,dcs_color
steps: 1000
set: {seed_offset: 1}
vary: {rssm.deter: [256, 512]}
jobs: 2
