# C-ORCA (corca_env.policies.corca.CorcaParams): ORCA plus left-hand-traffic rules; every default
# spelled out. Definitions of the terms below: corca_env/policies/corca/rules/base.py; one module
# per rule beside it.

orca:                         # the ORCA core, as configs/policies/orca.yaml
  neighbor_dist: 5.0
  max_neighbors: 10
  time_horizon: 2.0           # s; 2 s, not 5 s: see docs/decisions.md
  time_horizon_obst: 2.0
  radius: null
  safety_margin_m: 0.05
  max_speed: null
  slowdown_dist_m: 1.0
  perturbation_mps: 0.0       # no random nudge: measured, it does not break symmetric deadlocks
  diff_extra_radius_m: null
  route_around_walls: true    # once at a wall that hides the goal, steer round the wall's end
  route_engage_m: 0.3

rules:                        # each rule can be switched off alone
  right_priority: true        # give way (larger share) to a conflicting crossing robot on the right
  keep_left: true             # in a corridor with room for two lanes, keep to the left one
                              # (when: thresholds.lane_range_m); followers fall in behind
  overtaking: true            # pass slower robots on the right (or where only the left has room); overtaken keeps left
  left_turn: true             # rotate the preference left while it breaks a half-plane
  deadlock_recovery: true     # blocked robots yield by the compass convention
  squeeze: true               # stopped short of a gap: plan slower, with the margins that speed needs
  turn_guard: true            # diff: no turn that sweeps the own footprint into a neighbour's disc;
                              # move along the own axis instead
  brake_guard: true           # diff: along the heading no faster than can stop short of a neighbour's disc
  passage_priority: true      # who comes out of a doorway goes first; who waits clears the mouth
  echo_brake_guard: true      # diff: the brake guard also stops short of own sonar echoes that
                              # no known wall or perceived neighbour explains

thresholds:
  yield_share: 0.8            # share in a conflict one gives way in (0.5 otherwise; never below)
  right_min_deg: 15.0         # "on the right": bearing in [-right_max_deg, -right_min_deg]
  right_max_deg: 150.0
  same_direction_deg: 45.0    # neighbour velocity within this of the own direction of travel
  head_on_deg: 30.0           # ... within this of the opposite direction
  moving_mps: 0.05            # below this a robot is standing
  slower_mps: 0.1             # slower / faster by at least this along the own direction
  behind_deg: 30.0            # "behind": bearing within this of 180 deg
  overtake_range_m: 3.0
  overtake_clearance_m: 0.2   # lane change done once the lateral gap exceeds radii + this
  overtake_angle_deg: 30.0    # the overtaker heads at least this far off its direction, to its
                              # passing side (steeper where 30 deg would not clear the target)
  lane_offset_m: 0.3           # the overtaken robot's lane, left of its goal line
  lane_lookahead_m: 1.5
  lane_range_m: 0.0            # 0: keep left in every corridor; > 0: only while a robot coming
                               # head-on is this close
  lane_width_max_m: 4.0        # free width (to the known walls) below which a robot is in a
                               # corridor: lane a quarter width from the left wall, >= own radius
  lane_ahead_m: 3.0            # a lane also needs the corridor to go on this far ahead (0: off)
  passage_range_m: 3.0         # passage priority counts robots coming out within this distance
  left_turn_deg: 30.0         # measured: 20-30 deg broke standoffs, 5-10 deg did nothing
  block_speed_mps: 0.05       # own speed and ORCA's answer below this: blocked
  block_range_m: 0.5          # ... by a robot ahead within radii + this
  block_time_s: 2.0           # blocked this long: apply the compass convention
  yield_time_s: 3.0           # the yielding robot backs away this long
  yield_speed_mps: 0.35
  compass_deadband_m: 0.1
  stuck_time_s: 8.0           # no 0.25 m closer to the goal this long, a robot ahead: blocked too
  stuck_progress_m: 0.25      # (catches standoffs that jitter, as on sonar perception)
  squeeze_speed_mps: 0.2      # speed limit while squeezing; diff: tracking margin 0.02 m, not 0.07;
                              # omni: 2/7 of the safety margin and the robot clearance
  squeeze_time_s: 3.0         # a squeeze lasts this long once begun
  robot_clearance_m: 0.05     # other robots seen this much larger (walls: ORCA's margin only)
  echo_margin_m: 0.2          # echo brake guard: stop this short of an echo nothing known explains
  echo_range_m: 2.0           # ... of echoes this near (stopping from 0.7 m/s takes 0.5 m)
  echo_wall_tol_m: 0.1        # an echo this close to a known wall is the wall's ...
  echo_disc_tol_m: 0.1        # ... this close to a perceived neighbour's disc, the neighbour's
