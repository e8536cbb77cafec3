# The paper's protocol: eight robots in a 10 m walled room, starting on a 4 m circle facing each
# other; whenever a robot arrives it is sent to a random waypoint of the circle's 16 that no robot
# is heading for; 3600 simulated seconds.
scenario:
  name: roaming
  params: {num_robots: 8, waypoints: 16, side_m: 10.0, ring_radius_m: 4.0, jitter_m: 0.05, duration_s: 3600.0}
finish_mode: roam
