# Seeded random starts and goals in an 8 m square room (scaled with sqrt(num_robots / 8)).
scenario:
  name: random_arena
  params: {num_robots: 8, side_m: 8.0, duration_s: 60.0}
