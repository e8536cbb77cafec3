# Two rooms joined by a 1.2 m doorway (one bounding disc wide, not two); four robots per room swap.
scenario:
  name: doorway
  params: {num_robots: 8, gap_m: 1.2, room_width_m: 5.0, room_height_m: 6.0, jitter_m: 0.05, duration_s: 120.0}
