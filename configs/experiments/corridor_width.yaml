# ORCA, C-ORCA and the learned baseline in the head-on corridor (4 + 4 robots) at widths
# 2.0 ... 3.0 m: where does each get every robot through? (1.6 and 1.8 m cannot be built: the
# two-abreast starts overlap or leave no room for the jitter.)
# `corca eval --experiment configs/experiments/corridor_width.yaml
# --out runs/corridor_width --workers 2` (resumable; --episodes N for fewer seeds per point).
name: corridor_width
scenario: corridor_headon
policies:
  - {name: orca, label: ORCA}
  - {name: corca, label: C-ORCA}
  - {name: "sb3:models/ppo_baseline/model.zip", label: PPO baseline}   # needs the train extra
episodes: 20
seed: 0
video_s: 0.0
sweep:
  scenario_params.width_m: [2.0, 2.2, 2.4, 2.6, 2.8, 3.0]
quick: {episodes: 2, duration_s: 30.0}
