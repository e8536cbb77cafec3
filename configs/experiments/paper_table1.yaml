# The C-ORCA paper's Table 1 protocol: roaming, 8 Pioneer 3-ATs, v_max 0.7 m/s,
# 120 simulations of 3600 s each, every policy on the same seeds (episode k: seed + k).
name: paper_table1
scenario: roaming
policies:
  - {name: orca, label: ORCA}
  - {name: corca, label: C-ORCA}
episodes: 120
duration_s: 3600.0
seed: 0
video_s: 60.0
# `corca eval --experiment configs/experiments/paper_table1.yaml --quick` (CI) runs this instead:
quick: {episodes: 2, duration_s: 60.0}
