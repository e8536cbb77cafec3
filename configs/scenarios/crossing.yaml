# Walled four-way intersection, two robots per arm, each crossing straight over.
scenario:
  name: crossing
  params: {num_robots: 8, arm_width_m: 3.0, arm_length_m: 6.0, walled: true, duration_s: 60.0}
