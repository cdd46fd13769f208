# exs2d_coordinator configuration. Every key can be overridden by an environment variable:
# EXS2D_COORDINATOR_<KEY> with dots as underscores (planner.timeout_s -> EXS2D_COORDINATOR_PLANNER_TIMEOUT_S).
server:
  host: 127.0.0.1               # loopback for local runs; containers set 0.0.0.0
  port: 50051
  log_level: info
cell: deploy/cells/sim_default.yaml   # the same cell file as the arm gateway's
collision_padding_m: 0.005      # margin on every arm shape against the other arm and the environment (not its own links)
motion:
  approach_height_m: 0.10       # hover above pick and place
  support_clearance_m: 0.005    # held box's bottom slice ignored on pick ascent / place descent (rests on its support)
  gripper_dwell_s: 0.2
  speed_scale: 1.0              # fraction of each joint's speed limit
  return_to_park: true          # end each round parked: a clear view for the next capture
  max_motion_candidates: 3      # pairs motion-planned before falling back to one arm
  stagger_distance_m: 0.10      # an independent pair whose places are closer runs staggered: one places, then the other
  joint_carry_max_speed_mps: 0.10   # one object held by both arms: tool speed cap (a block riding on a tray slides)
  joint_carry_max_accel_mps2: 0.5   # and acceleration cap; 0: no cap
  fold_lift_m: 0.01             # a fold (a cloth's corner onto another): hover this low (a taller lift drags the cloth)
  fold_arc_height_m: 0.08       # a fold's transport: one arc this high over the straight line
relay:                          # handoff legs for a subtask no single arm can do end to end
  clearance_m: 0.02             # free margin around the object's footprint at the relay spot
  grid_step_m: 0.01             # spacing of the candidate spots on the table
  max_ik_candidates: 40         # free spots checked for both arms' reach before NOT_FOUND
planner:
  timeout_s: 0.5                # per free-space plan (RRT* uses all of it)
  simplify_timeout_s: 0.05
  motion_resolution_rad: 0.01   # edges are checked at this joint resolution
  max_planning_time_s: 5.0      # upper bound on a request's planning_time_s
scheduler:
  fixed_rule: by_side           # the `fixed` ablation: by_side | by_index_parity
