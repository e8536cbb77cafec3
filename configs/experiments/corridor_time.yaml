# The head-on corridor (2.0 m) given twice the time: whether C-ORCA's robots that have not
# arrived by the scenario's 90 s are stuck or slow, on both drives and under both finish modes,
# 50 seeds a point. What the keep-left section of docs/corca-study.md reports: `corca eval
# --experiment configs/experiments/corridor_time.yaml --workers 2 --out runs/corridor_time`
# (resumable; --episodes N for fewer seeds per point).
name: corridor_time
scenario: corridor_headon
policies:
  - {name: orca, label: ORCA}
  - {name: corca, label: C-ORCA}
episodes: 50
seed: 0
video_s: 0.0
sweep:
  env.duration_s: [90.0, 180.0]
  env.finish_mode: [park, hold]
  env.robot.drive: [diff, omni]
quick: {episodes: 2, duration_s: 30.0}
