# hrssm configuration presets.
#
# A run's configuration is `defaults`, then each preset named on the command line (left to right),
# then every `--set key=value`. A preset or override may only name keys that `defaults` defines,
# and its value must be convertible to the type of the default: an integer key takes integral
# numbers ("1e3" is fine), a float key takes any number, a bool key true/false, a list key a
# [a, b] list. Numbers like 1e6 are numbers (floats), as in the reference.
#
# This file is embedded into the program (src/train/configs_embedded.cpp); after editing it run
# configs/embed.sh, a test fails while the two differ.

defaults:
  # ---- run bookkeeping (spec 1.1); frame counts are env frames (policy steps x action_repeat) ----
  logdir: ""                 # empty: runs/<task>-<agent>-<seed>
  seed: 0
  deterministic_run: true
  steps: 1e6
  eval_every: 1e4
  eval_episode_num: 10
  log_every: 1e4
  reset_every: 0
  precision: 32
  checkpoint_every: 1e4      # frames between checkpoints (the reference writes latest.pt per eval chunk)
  device: cpu                # cpu | cuda | cuda:N
  threads: 0                 # torch intra-op threads; 0 = leave LibTorch's default
  tensorboard: true          # false = metrics.jsonl only (the reference's --simple_log)

  # ---- environment ----
  task: dmc_walker_walk      # dmc_<domain>_<task>
  size: [64, 64]
  envs: 4
  action_repeat: 2
  time_limit: 1000           # frames (500 policy steps)
  prefill: 2500              # policy steps summed over envs, NOT frames (spec 11.18)
  eval_noise: 0.0
  reward_EMA: true

  # ---- distractions (spec 9, dmc-tasks 5) ----
  distraction: none          # none | video | color_easy | color_hard | video_easy | video_hard | distracting_cs | sensor_cs
  img_source: video
  resource_files: "../distractors/*.mp4"   # natural-video distractor files (glob or folder)
  total_frames: 1000         # distractor frames kept in memory
  ds_resource_path: ".."     # parent of DAVIS/JPEGImages/480p
  distracting_cs_intensity: 0.1

  # ---- world model (spec 3) ----
  agent: hrssm               # hrssm | dreamer (the DreamerV3 baseline of spec 6)
  dyn_stoch: 32
  dyn_discrete: 32
  dyn_deter: 512
  dyn_hidden: 512
  dyn_input_layers: 1
  dyn_output_layers: 1
  dyn_rec_depth: 1
  dyn_cell: gru_layer_norm
  dyn_temp_post: true
  dyn_cont_stoch_size: 32    # HRSSM projection dim (spec 1.1 note)
  initial: learned
  unimix_ratio: 0.01
  units: 512
  reward_layers: 2
  cont_layers: 2
  value_layers: 2
  actor_layers: 2
  act: SiLU
  norm: LayerNorm
  cnn_depth: 32
  kernel_size: 4
  minres: 4
  reward_head: symlog_disc
  value_head: symlog_disc
  grad_heads: [decoder, reward, cont]   # heads whose loss gradient reaches the representation
  dyn_scale: 0.5
  rep_scale: 0.1
  kl_free: 1.0
  reward_scale: 1.0
  cont_scale: 1.0
  weight_decay: 0.0

  # ---- optimisation ----
  batch_size: 16
  batch_length: 64
  train_ratio: 512           # replayed steps per policy step: one update per 16*64/512 = 2 policy steps
  pretrain: 100
  model_lr: 1e-4
  opt_eps: 1e-8
  grad_clip: 1000.0
  actor_lr: 3e-5
  value_lr: 3e-5
  ac_opt_eps: 1e-5
  actor_grad_clip: 100.0
  value_grad_clip: 100.0
  opt: adam
  dataset_size: 1e6          # replay capacity in transitions
  slow_value_target: true
  slow_target_update: 1
  slow_target_fraction: 0.02

  # ---- behaviour (spec 7) ----
  discount: 0.997
  discount_lambda: 0.95
  imag_horizon: 15
  imag_gradient: dynamics
  imag_gradient_mix: 0.0
  imag_sample: true
  actor_dist: normal
  actor_entropy: 3e-4
  actor_state_entropy: 0.0
  actor_min_std: 0.1
  actor_max_std: 1.0
  action_unimix_ratio: 0.01
  expl_amount: 0.0
  eval_state_mean: false
  collect_dyn_sample: true
  behavior_stop_grad: true
  value_decay: 0.0

  # ---- HRSSM additions: masking (spec 4) and the CLI-only losses (spec 1.3) ----
  augmentation: []
  aug_prob: 1.0
  mask_ratio: 0.5
  patch_size: 10
  block_size: 4
  simsr_discount: 0.99
  dynamics_tau: 0.05
  encoder_tau: 0.05
  simsr_scale: 1.0
  mbr_scale: 1.0
  nomlr: false
  nosimsr: false
  # Corrections of reference quirks (spec 4, 11.7); false = the reference's behaviour.
  mask_per_sequence: false      # true: an independent cube per sequence instead of one per batch
  simsr_reward_next: false      # true: bisimulation uses r(s_t, a_t) (reward at t+1), not the one stored with o_t
  simsr_skip_boundaries: false  # true: pairs whose (t, t+1) crosses an episode start leave the loss

  # ---- replay (spec 2, 8) ----
  replay_seed: -1            # -1: stream "replay" of the run seed; >= 0: that fixed seed (the reference always uses 0)
  replay_on_disk: false      # keep replay chunks in memory-mapped files under <logdir>/replay_spill
  replay_chunk: 1024         # transitions per storage chunk

# The paper's network and schedule: exactly the defaults.
paper: {}

# A CPU-sized agent for 2 cores, sized by measurement (bench_train_step; README "Performance").
# On this CPU the step is compute-bound (the imagination from all B*T starts dominates), so: half
# the paper's deter/GRU width, a quarter of its MLP width, 16x16 latents (feature 512 instead of
# 1536), half the conv depth, and 16x16 batches (the GRU scan is the serial part). The schedule
# and rates come from the learning-check runs (README "Learning check", attempts v1-v6):
# action repeat 4 and one update per 2 policy steps (train_ratio 128) spend the few thousand
# updates a CPU hour holds on more distinct frames; the critic learns at 1e-3 (at 1.5e-4 its mean
# value was 41 against a λ-return target of ~150 after 3,500 updates), the model at 3e-4 (3x the
# paper's), the actor at the paper's 3e-5, and discount 0.99 (0.997 at action repeat 4 would mean
# a ~13 s horizon); the prefill is cut to 1000 policy steps. Default task cartpole_swingup, the
# task on which these settings learned (v6); on cartpole_balance no setting has beaten the zero
# action's 738 yet. 100k frames (~12k updates): the v6 runs still improved up to there
# (dreamerv3 192 at 36k frames, 377 at 100k).
small:
  dyn_stoch: 16
  dyn_discrete: 16
  dyn_deter: 256
  dyn_hidden: 256
  units: 128
  cnn_depth: 16
  batch_size: 16
  batch_length: 16           # still a multiple of block_size (4)
  action_repeat: 4
  train_ratio: 128
  discount: 0.99
  model_lr: 3e-4
  actor_lr: 3e-5
  value_lr: 1e-3
  prefill: 1000
  steps: 1e5
  eval_every: 4e3
  log_every: 2e3
  envs: 1
  eval_episode_num: 5
  task: dmc_cartpole_swingup

# Tiny everything: for smoke tests of the whole loop in seconds.
debug:
  dyn_stoch: 4
  dyn_discrete: 4
  dyn_deter: 32
  dyn_hidden: 32
  dyn_cont_stoch_size: 8
  units: 32
  cnn_depth: 4
  batch_size: 2
  batch_length: 8
  train_ratio: 16            # one update per policy step at 2x8 batches
  pretrain: 2
  prefill: 50
  steps: 400
  time_limit: 100
  envs: 1
  eval_every: 200
  eval_episode_num: 1
  log_every: 100
  checkpoint_every: 200
  imag_horizon: 5
  dataset_size: 1e4
  replay_chunk: 64
