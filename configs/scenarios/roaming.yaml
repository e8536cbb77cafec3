# The paper's protocol: eight robots in a 10 m walled room, starting on a 4 m circle facing each
# other, each sent to a new waypoint of the circle (a seeded random permutation per leg) whenever
# it arrives, for 3600 simulated seconds.
scenario:
  name: roaming
  params: {num_robots: 8, side_m: 10.0, ring_radius_m: 4.0, jitter_m: 0.05, duration_s: 3600.0}
finish_mode: roam
