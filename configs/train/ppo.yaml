# PPO hyperparameters, rl-zoo3 style: `default` plus one block per training scenario
# (`corca train --scenario <name>` merges the block onto `default`; `--set key=value` wins).
# Every robot of every env copy is one SB3 slot with shared parameters, so one rollout holds
# n_steps x robots x n_envs agent-steps. Keys are checked strictly (corca_env.training.config).
default:
  total_timesteps: 1000000
  n_envs: 1
  subprocess: false
  torch_threads: 1
  checkpoint_every: 200000
  observation: {neighbors: 0, frame_stack: 1}   # sonar only
  ppo:
    learning_rate: 3.0e-4
    n_steps: 256
    batch_size: 1024
    n_epochs: 5
    gamma: 0.99
    gae_lambda: 0.95
    clip_range: 0.2
    ent_coef: 0.0
    vf_coef: 0.5
    max_grad_norm: 0.5
    log_std_init: -0.5
    net_arch: [64, 64]
  eval: {every_steps: 0, episodes: 2, seed: 10000}

# Stage 0 of the shipped baseline (models/ppo_baseline): copy 0 runs random rooms, copy 1 the walled
# crossing (walls nearby), copy 2 the 2 m head-on corridor; robots park on arrival; sonar + the
# 4 nearest perceived neighbours; the passing-side shaping term (oncoming robots on the right).
# antipodal_jittered and roaming stay unseen for evaluation.
random_arena:
  total_timesteps: 3000000
  n_envs: 3
  mix: [crossing, corridor_headon]
  checkpoint_every: 1000000
  observation: {neighbors: 4, frame_stack: 1}
  reward: {progress: 1.0, arrival: 10.0, collision: -20.0, time: -0.01, halt: -0.05, passing: 0.05}
  ppo: {n_epochs: 10}
  eval: {every_steps: 500000, scenarios: [random_arena, crossing], episodes: 2, duration_s: 60.0}

# The two fine-tuning stages of the shipped baseline (models/ppo_baseline). Each starts from the
# weights of the stage before it (init_from: the default run folder of that stage's
# `corca train --scenario <block>`), with a fresh optimizer, on the same observation. Both add
# the `touching` term (per step in contact with another robot): from scratch it makes policies
# timid, but on a policy that already drives to its goals it takes the pushing out.
baseline_stage1:  # corridor-heavy: two of four copies are the 2 m head-on corridor
  scenario: random_arena
  init_from: runs/train/random_arena_seed0/model.zip
  total_timesteps: 1500000
  n_envs: 4
  mix: [crossing, corridor_headon, corridor_headon]
  checkpoint_every: 500000
  observation: {neighbors: 4, frame_stack: 1}
  reward: {progress: 1.0, arrival: 10.0, collision: -20.0, time: -0.01, halt: -0.05, passing: 0.05,
           touching: -0.2}
  ppo: {n_epochs: 10}
  eval: {every_steps: 500000, scenarios: [random_arena, crossing], episodes: 2, duration_s: 60.0}

baseline_stage2:  # crossing-heavy, a third of the learning rate: win the crossing back
  scenario: random_arena
  init_from: runs/train/baseline_stage1_seed0/model.zip
  total_timesteps: 1500000
  n_envs: 5
  mix: [crossing, crossing, corridor_headon, corridor_headon]
  checkpoint_every: 500000
  observation: {neighbors: 4, frame_stack: 1}
  reward: {progress: 1.0, arrival: 10.0, collision: -20.0, time: -0.01, halt: -0.05, passing: 0.05,
           touching: -0.2}
  ppo: {n_epochs: 10, learning_rate: 1.0e-4}
  eval: {every_steps: 500000, scenarios: [random_arena, crossing], episodes: 2, duration_s: 60.0}

# A fine-tuning stage under sonar-only perception (models/ppo_sonar): the shipped baseline's
# weights, stage 2's copies and rewards, but every neighbour slot is the sonar tracker's estimate
# (`perception.model: sonar`), so the policy learns to act on what its own sonar can tell it.
sonar_stage3:
  scenario: random_arena
  init_from: models/ppo_baseline/model.zip
  total_timesteps: 1500000
  n_envs: 5
  mix: [crossing, crossing, corridor_headon, corridor_headon]
  checkpoint_every: 500000
  env: {perception: {model: sonar}}
  observation: {neighbors: 4, frame_stack: 1}
  reward: {progress: 1.0, arrival: 10.0, collision: -20.0, time: -0.01, halt: -0.05, passing: 0.05,
           touching: -0.2}
  ppo: {n_epochs: 10, learning_rate: 1.0e-4}
  eval: {every_steps: 500000, scenarios: [random_arena, crossing], episodes: 2, duration_s: 60.0}

# The same curriculum's first stage with sonar ranges alone in the observation (no neighbour
# slots, so no estimate of any other robot): what a policy can learn from its own 16 ranges, goal
# and odometry, the alternative to sonar_stage3's estimated neighbours.
sonar_only:
  scenario: random_arena
  total_timesteps: 3000000
  n_envs: 3
  mix: [crossing, corridor_headon]
  checkpoint_every: 1000000
  observation: {neighbors: 0, frame_stack: 1}
  reward: {progress: 1.0, arrival: 10.0, collision: -20.0, time: -0.01, halt: -0.05, passing: 0.05}
  ppo: {n_epochs: 10}
  eval: {every_steps: 1000000, scenarios: [random_arena, crossing], episodes: 2, duration_s: 60.0}
