# The head-on corridor (4 + 4 robots) at widths 2.0 ... 4.0 m under both finish modes: `park`
# (arrived robots frozen, the default) and `hold` (arrived robots keep acting on their policy, as
# in RVO2). Where `park` seals the far end, `hold` lets the parked robots step aside.
# `corca eval --experiment configs/experiments/corridor_width_hold.yaml
# --out runs/corridor_width_hold --workers 2` (resumable; --episodes N for fewer seeds per point).
name: corridor_width_hold
scenario: corridor_headon
policies:
  - {name: orca, label: ORCA}
  - {name: corca, label: C-ORCA}
episodes: 20
seed: 0
video_s: 0.0
sweep:
  scenario_params.width_m: [2.0, 2.2, 2.4, 2.6, 2.8, 3.0, 3.2, 3.4, 3.6, 4.0]
  env.finish_mode: [park, hold]
quick: {episodes: 2, duration_s: 30.0}
