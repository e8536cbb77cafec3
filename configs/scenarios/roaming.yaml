# The paper's protocol: eight robots in a 7 m walled room, facing each other, each sent to a new
# waypoint whenever it arrives, for 3600 simulated seconds.
scenario:
  name: roaming
  params: {num_robots: 8, side_m: 7.0, ring_radius_m: 2.7, jitter_m: 0.05, duration_s: 3600.0}
finish_mode: roam
