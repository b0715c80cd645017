# Whether `precision: bf16` on the CPU learns as float32 does: the evidence the bfloat16 path
# needs before it could become a default (docs/performance.md, "bfloat16 on the CPU").
#
# What it runs: hrssm, `small` preset, cartpole_swingup without distraction, 2 seeds, 50k frames,
# once with float32 and once with bfloat16 products and convolutions; the report's groups are
# `hrssm precision=32` and `hrssm precision=bf16`, their curves side by side.
# Cost: 4 runs of 50k frames (~6k gradient steps each). On 2 cores with `--jobs 2 --threads 1`,
# a run takes ~35-45 min, so ~1.5 h in all. Needs a CPU with AVX512_BF16 (bf16 is refused with
# exit 2 elsewhere); no media.
#
# Run:    hrssm sweep --file experiments/cpu-bf16.yaml --out sweeps/cpu-bf16
# Report: hrssm report sweeps/cpu-bf16 --out reports/cpu-bf16 --at 4.8e4 (the last eval: every 4k frames)
agents: [hrssm]
tasks: [cartpole_swingup]
seeds: [0, 1]
distractions: [none]
preset: small
steps: 5e4
vary:
  precision: ["32", bf16]
jobs: 2
threads: 1
