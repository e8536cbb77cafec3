# As antipodal, with starts jittered by up to 5 cm (seeded), which breaks the exact symmetry.
scenario:
  name: antipodal
  params: {num_robots: 8, radius_m: 4.0, jitter_m: 0.05, duration_s: 60.0}
