# hrssm configuration: the defaults, the presets, and the names the older flat layout used.
#
# A run's configuration is `defaults`, then each preset named on the command line (left to
# right), then every `--set key=value` (command-line flags such as --task or --distraction are
# sugar for such overrides). Keys are `block.key` (`rssm.deter`) or top-level (`seed`); each
# module reads its own block (C++: ConfigBlock in src/common/config.h), and a block key that no
# module reads fails the config tests. A preset or override may only name keys that `defaults`
# defines (or one of the `aliases` below), and its value must convert to the type of the
# default: an integer key takes integral numbers ("1e3" is fine), a float key any number, a bool
# true/false, a list a [a, b] list. Numbers like 1e6 are numbers (floats), as in the reference.
#
# Numbers and names follow the reference's `dmc_vision` configuration (docs/spec.md §1.1).
# This file is embedded into the program (src/common/configs_embedded.cpp); after editing it run
# configs/embed.sh: a test fails while the two differ.

defaults:
  config_version: 2          # layout of the saved config.yaml; version 1 (flat keys) is migrated on load
  agent: hrssm               # hrssm, its ablations (hrssm-nomask, ...), dreamerv3, dreamerv3-nodecoder
  task: dmc_walker_walk      # dmc_<domain>_<task>, or a name from `hrssm tasks`
  seed: 0                    # run seed: every random stream (resets, distractions, policy, replay, masks, init) derives from it
  logdir: ""                 # empty: runs/<task>-<agent>-<seed>
  device: auto               # auto (cuda when available) | cpu | cuda | cuda:N
  threads: 0                 # torch intra-op threads; 0 = OMP_NUM_THREADS when set, else the number of hardware cores
  precision: "32"            # "32"; bf16: bfloat16 products and convolutions (CPUs with AVX512_BF16; CUDA: bfloat16 autocast); on CUDA also "16" (float16 autocast, dynamic loss scale)
  cpu_matmul: auto           # linear layers on the CPU: auto (dnnl when built with oneDNN) | dnnl | blas (LibTorch's)
  cpu_norm: auto             # LayerNorm(+SiLU / + GRU gates) on the CPU: auto (= fused: nn/norm.h's kernels) | fused | plain (LibTorch's)
  deterministic_run: true    # torch's deterministic algorithms (warn-only where none exists)
  batch_size: 16             # sequences per gradient step (global over data-parallel ranks)
  batch_length: 64           # steps per sequence; a multiple of hrssm.block_size

  run:                       # the training loop; frame counts are env frames (policy steps x action repeat)
    steps: 1e6               # env frames to train for
    envs: 4                  # train envs, and as many eval envs
    prefill: 2500            # policy steps summed over envs, NOT frames (docs/spec.md §11.18)
    pretrain: 100            # gradient steps at the first training call
    train_ratio: 512         # replayed steps per policy step: one update per 16*64/512 = 2 policy steps
    eval_every: 1e4          # frames between evaluations
    eval_episodes: 10        # episodes per evaluation
    log_every: 1e4           # frames between metrics.jsonl rows
    checkpoint_every: 1e4    # the reference writes latest.pt per eval chunk
    keep_checkpoints: []     # frames (e.g. [1e5, 2.5e5, 5e5]) at which to keep checkpoints/frames-<F>.pt (no replay) for eval/probe --at
    tensorboard: true        # false = metrics.jsonl only (the reference's --simple_log)
    tensorboard_media: true  # TensorBoard media: each eval's first episode as a GIF, the config as text, hparams (false = scalars only)
    video_pred_every: 1e4    # frames between the world model's videos (media on): open-loop prediction (decoder), masked inputs (masking); 0 = never
    max_nonfinite_steps: 20  # NaN/Inf losses or gradients skip the step; this many in a row stop the run (exit code 3)

  env:
    size: [64, 64]           # [height, width]
    action_repeat: 2         # control steps per agent step (rewards summed)
    time_limit: 1000         # frames (500 policy steps)
    camera: -1               # -1 = the task's own camera (TaskTraits::default_camera)
    gl: auto                 # auto (EGL on a GPU, else OSMesa) | osmesa | egl
    quality: fast            # fast | reference (dm_control's 640x480 4x-MSAA buffer)
    shadows: true            # render shadows

  distraction:               # docs/tasks.md ("Distractions", §5)
    mode: none               # none | video | color_easy | color_hard | video_easy | video_hard | camera | distracting_cs | images
    source: procedural       # video, image or folder; procedural[:K] = the built-in generator
    eval_mode: ""            # "" = the training mode
    eval_source: ""          # "" = the training source
    color: false             # video: colour frames instead of grey
    key: ""                  # segmentation | blue | green; "" = the mode's default
    playback: ""             # stream | episode | sequence; "" = the mode's default
    difficulty: 0.1          # camera / distracting_cs scale (easy 0.1, medium 0.2, hard 0.3)
    frames: 1000             # video stream bank size
    dcs_videos: 0            # distracting_cs clips; 0 = from the difficulty
    sky_size: 256            # distracting_cs sky texture side (the reference: 800)
    cache_mb: 512            # decoded-clip cache bound per source

  encoder:                   # docs/spec.md §3.2 (the decoder mirrors it)
    depth: 32                # channels of the first conv stage (doubling per stage)
    minres: 4                # spatial size at which the conv stack stops

  rssm:                      # docs/spec.md §3.3
    deter: 512               # GRU (deterministic state) width
    hidden: 512              # width of the layers around the GRU
    stoch: 32                # categorical latents
    classes: 32              # classes per categorical latent
    unimix: 0.01             # uniform mix into the latent distributions

  heads:                     # reward and continue MLPs (docs/spec.md §3.4)
    units: 512               # units per layer
    layers: 2                # hidden layers

  model:                     # the world-model optimiser and KL
    lr: 1e-4                 # Adam learning rate
    eps: 1e-8                # Adam epsilon
    grad_clip: 1000.0        # gradient norm clip
    weight_decay: 0.0        # Adam's L2 term
    kl_free: 1.0             # free bits of the KL terms (nats)
    grad_heads: [decoder, reward, cont]   # heads whose loss reaches the representation (those an agent has)

  loss_scales:               # world-model loss terms; a term with scale 0 is not built
    dyn: 0.5                 # KL dynamics term
    rep: 0.1                 # KL representation term
    image: 1.0               # dreamerv3's decoder
    reward: 1.0              # reward head
    cont: 1.0                # continue head
    mbr: 1.0                 # HRSSM latent reconstruction
    simsr: 1.0               # HRSSM bisimulation

  hrssm:                     # cube masking and the EMA raw branch (docs/spec.md §4, §5)
    mask_ratio: 0.5          # fraction of patches masked
    patch_size: 10           # mask patch side in pixels (a 6x6 grid at 64x64)
    block_size: 4            # consecutive frames sharing one mask (the cube)
    projection_dim: 32       # the reference's dyn_cont_stoch_size
    simsr_discount: 0.99     # discount of the bisimulation target
    simsr_reward_scale: -1.0 # rewards x this in the bisimulation loss only; -1 = the task's (1 for DMC, 2/6.5 lift_cube, 2/10 turn_faucet)
    encoder_tau: 0.05        # EMA rate of the raw-branch encoder, per step
    dynamics_tau: 0.05       # EMA rate of the raw-branch RSSM, per step
    # Corrections of reference quirks (docs/spec.md §4, §11.7); false = the reference's behaviour.
    mask_per_sequence: false       # an independent cube per sequence instead of one per batch
    simsr_reward_next: false       # bisimulation uses r(s_t, a_t) (reward at t+1), not the one stored with o_t
    simsr_skip_boundaries: false   # pairs whose (t, t+1) crosses an episode start leave the loss

  actor:                     # docs/spec.md §3.5, §7
    layers: 2                # hidden layers
    units: 512               # units per layer
    min_std: 0.1             # lower bound of the action std
    max_std: 1.0             # upper bound of the action std
    entropy: 3e-4            # entropy bonus scale
    lr: 3e-5                 # Adam learning rate
    eps: 1e-5                # Adam epsilon
    grad_clip: 100.0         # gradient norm clip

  critic:                    # docs/spec.md §7
    layers: 2                # hidden layers
    units: 512               # units per layer
    lr: 3e-5                 # Adam learning rate
    eps: 1e-5                # Adam epsilon
    grad_clip: 100.0         # gradient norm clip
    slow_target: true        # regularise toward a slow EMA copy of the critic
    slow_target_update: 1    # gradient steps between slow-critic updates
    slow_target_fraction: 0.02 # EMA rate of the slow critic

  behavior:                  # imagination and acting (docs/spec.md §7)
    discount: 0.997          # discount of imagined returns
    lambda: 0.95             # lambda of the lambda-returns
    horizon: 15              # imagination steps
    imag_sample: true        # sample the latents in imagination (false: their mode)
    return_normalization: true   # the reference's reward_EMA
    collect_dyn_sample: true     # sample the posterior while acting
    expl_amount: 0.0             # std of Gaussian noise on training actions (clipped to [-1, 1])
    eval_noise: 0.0              # the same on evaluation actions

  replay:                    # docs/spec.md §2, §8
    size: 1e6                # capacity in transitions
    chunk: 1024              # transitions per storage chunk
    seed: -1                 # -1: stream "replay" of the run seed; >= 0: that fixed seed (the reference always uses 0)
    on_disk: false           # keep replay chunks in memory-mapped files under <logdir>/replay_spill

  dist:                      # data-parallel training on c10d (README "Scaling out"); 1 rank = no process group at all
    world_size: 1            # ranks; `--nproc N` on one machine, or torchrun's WORLD_SIZE. batch_size is GLOBAL (split evenly)
    backend: auto            # auto (nccl for CUDA devices when built with it, else gloo) | gloo | nccl
    bucket_mb: 25            # gradient all-reduce bucket size in MiB (torch DDP's default)
    timeout: 1800.0          # seconds one collective waits for the other ranks (rank 0 evaluates while they wait)
    connect_timeout: 60.0    # seconds the rendezvous waits for rank 0's store and for every rank to join

# The paper's network and schedule: exactly the defaults.
paper: {}

# A CPU-sized agent for 2 cores, sized by measurement (bench_train_step; docs/performance.md).
# On this CPU the step is compute-bound (the imagination from all B*T starts dominates), so: half
# the paper's deter/GRU width, a quarter of its MLP width, 16x16 latents (feature 512 instead of
# 1536), half the conv depth, and 16x16 batches (the GRU scan is the serial part). The schedule
# and rates come from the learning-check runs (docs/learning-check.md, attempts v1-v6):
# action repeat 4 and one update per 2 policy steps (train_ratio 128) spend the few thousand
# updates a CPU hour holds on more distinct frames; the critic learns at 1e-3 (at 1.5e-4 its mean
# value was 41 against a λ-return target of ~150 after 3,500 updates), the model at 3e-4 (3x the
# paper's), the actor at the paper's 3e-5, and discount 0.99 (0.997 at action repeat 4 would mean
# a ~13 s horizon); the prefill is cut to 1000 policy steps. Default task cartpole_swingup, the
# task on which these settings learned (v6); on cartpole_balance no setting has beaten the zero
# action's 738 yet. 100k frames (~12k updates): the v6 runs still improved up to there
# (dreamerv3 192 at 36k frames, 377 at 100k).
small:
  task: dmc_cartpole_swingup
  batch_size: 16
  batch_length: 16           # still a multiple of hrssm.block_size (4)
  run: {steps: 1e5, envs: 1, prefill: 1000, train_ratio: 128, eval_every: 4e3, eval_episodes: 5, log_every: 2e3}
  env: {action_repeat: 4}
  encoder: {depth: 16}
  rssm: {deter: 256, hidden: 256, stoch: 16, classes: 16}
  heads: {units: 128}
  model: {lr: 3e-4}
  actor: {units: 128, lr: 3e-5}
  critic: {units: 128, lr: 1e-3}
  behavior: {discount: 0.99}

# Tiny everything: for smoke tests of the whole loop in seconds.
debug:
  batch_size: 2
  batch_length: 8
  run: {steps: 400, envs: 1, prefill: 50, pretrain: 2, train_ratio: 16, eval_every: 200, eval_episodes: 1, log_every: 100, checkpoint_every: 200}
  env: {time_limit: 100}
  encoder: {depth: 4}
  rssm: {deter: 32, hidden: 32, stoch: 4, classes: 4}
  heads: {units: 32}
  hrssm: {projection_dim: 8}
  actor: {units: 32}
  critic: {units: 32}
  behavior: {horizon: 5}
  replay: {size: 1e4, chunk: 64}

# Realistic ManiSkill (docs/tasks.md "Manipulation tasks"): the HRSSM reference's
# `realistic_maniskill` configuration block on the paper's
# networks: action repeat 1, 100-step episodes, train ratio 512, 500k frames, 4 envs; the
# background is a still image per episode (mode images; --distraction-source DIR for a folder of
# photos, else the built-in procedural source). Default task lift_cube (or --task turn_faucet).
maniskill:
  task: lift_cube
  run: {steps: 5e5, envs: 4, train_ratio: 512}
  env: {action_repeat: 1, time_limit: 100}
  distraction: {mode: images}

# The same tasks with the CPU-sized agent of `small` (its networks, batch 16 x 16, the critic at
# 1e-3, discount 0.99) and a CPU-hour schedule: 1 env, one update per 2 policy steps (train ratio
# 128 of 16 x 16 replayed steps), 100k frames (1,000 episodes), eval every 5k frames over 5.
maniskill_small:
  task: lift_cube
  batch_size: 16
  batch_length: 16
  run: {steps: 1e5, envs: 1, prefill: 1000, train_ratio: 128, eval_every: 5e3, eval_episodes: 5, log_every: 2e3}
  env: {action_repeat: 1, time_limit: 100}
  distraction: {mode: images}
  encoder: {depth: 16}
  rssm: {deter: 256, hidden: 256, stoch: 16, classes: 16}
  heads: {units: 128}
  model: {lr: 3e-4}
  actor: {units: 128, lr: 3e-5}
  critic: {units: 128, lr: 1e-3}
  behavior: {discount: 0.99}

# The flat names of the reference (and of config.yaml files of config_version 1): each stands
# for the key(s) it names. `--set dyn_deter=256` is `--set rssm.deter=256`.
aliases:
  steps: run.steps
  envs: run.envs
  prefill: run.prefill
  pretrain: run.pretrain
  train_ratio: run.train_ratio
  eval_every: run.eval_every
  eval_episode_num: run.eval_episodes
  log_every: run.log_every
  checkpoint_every: run.checkpoint_every
  tensorboard: run.tensorboard
  size: env.size
  action_repeat: env.action_repeat
  time_limit: env.time_limit
  distraction: distraction.mode
  total_frames: distraction.frames
  distracting_cs_intensity: distraction.difficulty
  cnn_depth: encoder.depth
  minres: encoder.minres
  dyn_deter: rssm.deter
  dyn_hidden: rssm.hidden
  dyn_stoch: rssm.stoch
  dyn_discrete: rssm.classes
  unimix_ratio: rssm.unimix
  units: [heads.units, actor.units, critic.units]
  reward_layers: heads.layers
  cont_layers: heads.layers
  actor_layers: actor.layers
  value_layers: critic.layers
  model_lr: model.lr
  opt_eps: model.eps
  grad_clip: model.grad_clip
  weight_decay: model.weight_decay
  kl_free: model.kl_free
  grad_heads: model.grad_heads
  dyn_scale: loss_scales.dyn
  rep_scale: loss_scales.rep
  reward_scale: loss_scales.reward
  cont_scale: loss_scales.cont
  mbr_scale: loss_scales.mbr
  simsr_scale: loss_scales.simsr
  mask_ratio: hrssm.mask_ratio
  patch_size: hrssm.patch_size
  block_size: hrssm.block_size
  dyn_cont_stoch_size: hrssm.projection_dim
  simsr_discount: hrssm.simsr_discount
  encoder_tau: hrssm.encoder_tau
  dynamics_tau: hrssm.dynamics_tau
  mask_per_sequence: hrssm.mask_per_sequence
  simsr_reward_next: hrssm.simsr_reward_next
  simsr_skip_boundaries: hrssm.simsr_skip_boundaries
  actor_lr: actor.lr
  actor_entropy: actor.entropy
  actor_min_std: actor.min_std
  actor_max_std: actor.max_std
  actor_grad_clip: actor.grad_clip
  value_lr: critic.lr
  value_grad_clip: critic.grad_clip
  ac_opt_eps: [actor.eps, critic.eps]
  slow_value_target: critic.slow_target
  slow_target_update: critic.slow_target_update
  slow_target_fraction: critic.slow_target_fraction
  discount: behavior.discount
  discount_lambda: behavior.lambda
  imag_horizon: behavior.horizon
  imag_sample: behavior.imag_sample
  reward_EMA: behavior.return_normalization
  collect_dyn_sample: behavior.collect_dyn_sample
  expl_amount: behavior.expl_amount
  eval_noise: behavior.eval_noise
  dataset_size: replay.size
  replay_chunk: replay.chunk
  replay_seed: replay.seed
  replay_on_disk: replay.on_disk

# Keys of config_version 1 that nothing read (each accepted only one value, or none): a saved
# config.yaml that has them still loads, and they are dropped; `--set` on them is an unknown key.
# nomlr / nosimsr: true becomes loss_scales.mbr / loss_scales.simsr = 0.
retired: [reset_every, img_source, resource_files, ds_resource_path, dyn_input_layers, dyn_output_layers,
          dyn_rec_depth, dyn_cell, dyn_temp_post, initial, act, norm, kernel_size, reward_head, value_head,
          opt, imag_gradient, imag_gradient_mix, actor_dist, actor_state_entropy, action_unimix_ratio,
          eval_state_mean, behavior_stop_grad, value_decay, augmentation, aug_prob, nomlr, nosimsr]
