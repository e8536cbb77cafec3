# The C-ORCA paper's Table 1 protocol (configs/experiments/paper_table1.yaml) with sonar-only
# perception: every robot estimates its neighbours from its own 16 sonar ranges and pose
# (corca_env/sensors/sonar_tracker.py, docs/sonar_tracker.md) instead of reading their states.
# roaming, 8 Pioneer 3-ATs, v_max 0.7 m/s, 120 simulations of 3600 s each, same seeds per policy.
name: paper_table1_sonar
scenario: roaming
policies:
  - {name: orca, label: ORCA}
  - {name: corca, label: C-ORCA}
episodes: 120
duration_s: 3600.0
seed: 0
env:
  perception: {model: sonar}
video_s: 60.0
# `corca eval --experiment configs/experiments/paper_table1_sonar.yaml --quick` runs this instead:
quick: {episodes: 2, duration_s: 60.0}
