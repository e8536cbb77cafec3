# ORCA reference policy (corca_env.policies.orca.OrcaParams); every default spelled out.
# Names follow RVO2's addAgent arguments in snake_case.

neighbor_dist: 5.0        # m, robots closer than this are considered
max_neighbors: 10         # the nearest this many give a constraint
time_horizon: 2.0         # s, robot-robot velocity obstacle horizon (docs/decisions.md)
time_horizon_obst: 2.0    # s, wall velocity obstacle horizon
radius: null              # m, null = the robot's own bounding radius (0.438 m for the P3-AT)
safety_margin_m: 0.05     # m, added to the radius above
max_speed: null           # m/s, null = the robot's own speed limit
slowdown_dist_m: 1.0      # m, preferred speed falls linearly to 0 inside this goal distance
perturbation_mps: 0.0     # m/s, RVO2-examples symmetry-breaking nudge; 0 = off, seeded when on
diff_extra_radius_m: null # m, extra radius on diff drive; null = drive.tracking_error_bound
route_around_walls: true  # once at a wall that hides the goal, steer round the wall's end
route_engage_m: 0.3       # m, routing starts within the ORCA radius plus this of a wall
