scenario: random_arena
mix:
- crossing
- crossing
- corridor_headon
- corridor_headon
scenario_params: {}
copy_params: []
env:
  perception:
    model: sonar
observation:
  neighbors: 4
  frame_stack: 1
reward:
  progress: 1.0
  arrival: 10.0
  collision: -20.0
  time: -0.01
  halt: -0.05
  passing: 0.05
  passing_range_m: 2.0
  passing_lane_m: 0.5
  clearance: 0.0
  clearance_m: 0.25
  touching: -0.2
seed: 0
total_timesteps: 1500000
n_envs: 5
subprocess: false
torch_threads: 1
checkpoint_every: 500000
ppo:
  learning_rate: 0.0001
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  log_std_init: -0.5
  net_arch:
  - 64
  - 64
eval:
  every_steps: 500000
  scenarios:
  - random_arena
  - crossing
  episodes: 2
  seed: 10000
  duration_s: 60.0
init_from: models/ppo_baseline/model.zip
