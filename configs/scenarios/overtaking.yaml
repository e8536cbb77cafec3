# One-way corridor: four slow robots (0.3 m/s) ahead of four fast ones whose goals lie further on.
scenario:
  name: overtaking
  params: {num_robots: 8, width_m: 3.7, slow_speed_mps: 0.3, jitter_m: 0.05, duration_s: 120.0}
