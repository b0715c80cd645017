# resolved hrssm configuration (configs/configs.yaml layout)
config_version: 2
agent: hrssm
task: cartpole_swingup
seed: 0
logdir: "sweeps/cpu-bf16/runs/cartpole_swingup-none-hrssm-s0-precision=32"
device: auto
threads: 1
precision: "32"
cpu_matmul: auto
cpu_norm: auto
deterministic_run: true
batch_size: 16
batch_length: 16
run:
  steps: 50000.0
  envs: 1
  prefill: 1000
  pretrain: 100
  train_ratio: 128
  eval_every: 4000.0
  eval_episodes: 5
  log_every: 2000.0
  checkpoint_every: 10000.0
  keep_checkpoints: []
  tensorboard: true
  tensorboard_media: true
  video_pred_every: 10000.0
  max_nonfinite_steps: 20
env:
  size: [64, 64]
  action_repeat: 4
  time_limit: 1000
  camera: -1
  gl: auto
  quality: fast
  shadows: true
distraction:
  mode: none
  source: procedural
  eval_mode: ""
  eval_source: ""
  color: false
  key: ""
  playback: ""
  difficulty: 0.1
  frames: 1000
  dcs_videos: 0
  sky_size: 256
  cache_mb: 512
encoder:
  depth: 16
  minres: 4
rssm:
  deter: 256
  hidden: 256
  stoch: 16
  classes: 16
  unimix: 0.01
heads:
  units: 128
  layers: 2
model:
  lr: 0.0003
  eps: 1e-08
  grad_clip: 1000.0
  weight_decay: 0.0
  kl_free: 1.0
  grad_heads: [decoder, reward, cont]
loss_scales:
  dyn: 0.5
  rep: 0.1
  image: 1.0
  reward: 1.0
  cont: 1.0
  mbr: 1.0
  simsr: 1.0
hrssm:
  mask_ratio: 0.5
  patch_size: 10
  block_size: 4
  projection_dim: 32
  simsr_discount: 0.99
  simsr_reward_scale: -1.0
  encoder_tau: 0.05
  dynamics_tau: 0.05
  mask_per_sequence: false
  simsr_reward_next: false
  simsr_skip_boundaries: false
actor:
  layers: 2
  units: 128
  min_std: 0.1
  max_std: 1.0
  entropy: 0.0003
  lr: 3e-05
  eps: 1e-05
  grad_clip: 100.0
critic:
  layers: 2
  units: 128
  lr: 0.001
  eps: 1e-05
  grad_clip: 100.0
  slow_target: true
  slow_target_update: 1
  slow_target_fraction: 0.02
behavior:
  discount: 0.99
  lambda: 0.95
  horizon: 15
  imag_sample: true
  return_normalization: true
  collect_dyn_sample: true
  expl_amount: 0.0
  eval_noise: 0.0
replay:
  size: 1000000.0
  chunk: 1024
  seed: -1
  on_disk: false
dist:
  world_size: 1
  backend: auto
  bucket_mb: 25
  timeout: 1800.0
  connect_timeout: 60.0
