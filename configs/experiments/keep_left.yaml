# The default C-ORCA (keep-left on, a lane in every corridor) against C-ORCA whose lane is used
# only while a robot coming head-on is within 3 m (the previous release) and against C-ORCA with
# keep-left off, in every scenario of the study, on both drives, the same 50 seeds per point
# (exact perception). What the keep-left section of docs/corca-study.md reports:
# `corca eval --experiment configs/experiments/keep_left.yaml --workers 2 --out runs/keep_left`
# (resumable; --episodes N for fewer seeds per point).
name: keep_left
scenario: crossing
policies:
  - {name: corca, label: C-ORCA}
  - {name: corca, label: C-ORCA lane near 3 m, params: {thresholds: {lane_range_m: 3.0}}}
  - {name: corca, label: C-ORCA no keep-left, params: {rules: {keep_left: false}}}
episodes: 50
seed: 0
video_s: 0.0
sweep:
  scenario: [antipodal, antipodal_jittered, corridor_headon, crossing, doorway, overtaking, random_arena]
  env.robot.drive: [diff, omni]
quick: {episodes: 2, duration_s: 30.0}
