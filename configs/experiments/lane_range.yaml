# When the keep-left lane is used, in the head-on corridor: in every corridor (the default),
# only while a robot coming head-on is within 5 m (as far as the default perception sees), or
# within 3 m (the previous release); corridor widths where two lanes fit on diff, both finish
# modes, 50 seeds a point. What the keep-left section of docs/corca-study.md reports:
# `corca eval --experiment configs/experiments/lane_range.yaml --workers 2 --out runs/lane_range`
# (resumable; --episodes N for fewer seeds per point).
name: lane_range
scenario: corridor_headon
policies:
  - {name: corca, label: C-ORCA}
  - {name: corca, label: C-ORCA lane near 5 m, params: {thresholds: {lane_range_m: 5.0}}}
  - {name: corca, label: C-ORCA lane near 3 m, params: {thresholds: {lane_range_m: 3.0}}}
episodes: 50
seed: 0
video_s: 0.0
sweep:
  scenario_params.width_m: [2.2, 2.6, 3.0, 3.4]
  env.finish_mode: [park, hold]
quick: {episodes: 2, duration_s: 30.0}
