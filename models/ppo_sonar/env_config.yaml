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
  model: sonar
  tracker:
    max_tracks: 12
    wall_margin_m: 0.1
    wall_margin_per_m: 0.02
    cluster_gap_m: 0.5
    cluster_width_m: 0.7
    center_offset_m: 0.24
    sigma_along_m: 0.1
    sigma_across_m: 0.18
    cone_across_gain: 0.5
    accel_std_mps2: 0.5
    init_speed_std_mps: 0.5
    gate_chi2: 9.21
    gate_max_m: 1.0
    spawn_exclusion_m: 0.8
    confirm_hits: 3
    confirm_window: 5
    tentative_max_miss_steps: 2
    coast_max_steps: 20
    coast_speed_decay_s: 2.0
    coast_accel_std_mps2: 0.2
    max_position_std_m: 0.75
    negative_core_shrink_m: 0.05
    negative_margin_m: 0.1
    push_std_m: 0.1
    negative_kill_steps: 2
    merge_m: 0.5
    max_speed_mps: 1.0
    radius_std_gain: 1.0
    radius_inflation_max_m: 0.2
    near_m: 1.5
    near_ahead_m: 2.0
    ahead_half_angle_deg: 30.0
    near_coast_max_steps: 50
    tentative_inflation_m: 0.1
    velocity_deadband_std: 0.75
    gap_push_m: 0.0
    cone_overlap_tol_m: 0.15
    edge_entry_m: 0.27
    edge_exit_m: 0.36
    edge_std_m: 0.06
    edge_min_move_m: 0.01
    transit_sigma_across_m: 0.25
    report_coast_max_steps: 5
    report_coast_near_m: 2.0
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
