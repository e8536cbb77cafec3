# Eight robots on a 4 m circle swap to the opposite point; exact symmetry (ORCA may deadlock).
scenario:
  name: antipodal
  params: {num_robots: 8, radius_m: 4.0, jitter_m: 0.0, duration_s: 60.0}
