# Two groups of four meet head-on in a 2 m wide corridor (two bounding discs abreast).
scenario:
  name: corridor_headon
  params: {num_robots: 8, width_m: 2.0, length_m: 10.0, jitter_m: 0.05, duration_s: 90.0}
