scenario:
  name: random_arena
  params:
    num_robots: 8
    side_m: 8.0
    duration_s: 60.0
robot:
  length_m: 0.626
  width_m: 0.505
  footprint_offset_m: -0.045
  mass_kg: 12.0
  drive: diff
  max_speed_mps: 0.7
  max_turn_rate_dps: 100.0
  max_accel_mps2: 0.5
  max_turn_accel_dps2: 90.0
sim:
  dt_s: 0.1
  substeps: 4
sonar:
  model: single_ray
  range_min_m: 0.1
  range_max_m: 5.0
  cone_fov_deg: 30.0
  cone_rays: 5
  noise_std_m: 0.0
  dropout_prob: 0.0
perception:
  range_m: 5.0
  line_of_sight: false
  position_noise_std_m: 0.0
  velocity_noise_std_mps: 0.0
  wall_range_m: 5.0
observation:
  neighbors: 4
  frame_stack: 1
reward:
  progress: 1.0
  arrival: 10.0
  collision: -20.0
  time: -0.01
  halt: -0.05
  passing: 0.05
  passing_range_m: 2.0
  passing_lane_m: 0.5
  clearance: 0.0
  clearance_m: 0.25
  touching: -0.2
monitor:
  v_halt_mps: 0.05
  w_halt_radps: 0.2
  t_halt_s: 1.0
  pcs_horizon_s: 0.5
  t_deadlock_s: 10.0
  progress_eps_m: 0.2
  stuck_speed_mps: 1.0e-06
  speed_bin_mps: 0.05
finish_mode: park
goal_tolerance_m: 0.3
duration_s: null
max_cycles: null
render_fps: 10
