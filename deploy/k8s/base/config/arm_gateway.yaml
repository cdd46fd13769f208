# exs2d_arm_gateway configuration. Every key can be overridden by an environment variable:
# EXS2D_ARM_GATEWAY_<KEY> with dots as underscores (backend -> EXS2D_ARM_GATEWAY_BACKEND).
# Switching the cell from simulation to the two Pro 630 arms is config only:
#   backend: elephant, cell: deploy/cells/pro630_lab.yaml (controller addresses per arm in that file, or
#   elephant.arms.<arm>.address below).
server:
  host: 127.0.0.1               # loopback for local runs; containers set 0.0.0.0
  port: 50054
  log_level: info
backend: sim                    # sim | elephant | fake
cell: deploy/cells/sim_default.yaml   # relative to the working directory, or absolute
progress_period_s: 0.1          # shared-clock seconds between two progress events of ExecuteRound
safety:
  start_tolerance_rad: 0.01     # first waypoint vs the arm's current joints
  speed_tolerance: 0.05         # allowed excess over each joint's speed limit
  check_resolution_rad: 0.02    # collision checks along the path: largest joint step between samples
  support_clearance_m: 0.005    # a carried box's bottom slice left out (>= the coordinator's motion.support_clearance_m)
  # The tool-tip envelope is the cell's (safety_envelope: in the cell YAML), shared with the coordinator.
sim:
  max_worlds: 64                # worlds alive at once besides the default one (CreateWorld: RESOURCE_EXHAUSTED)
  max_worlds_per_client: 32     # of them, held by one client (bearer token, else peer host); <= max_worlds
  world_idle_timeout_s: 600     # a world no RPC named this long is deleted; 0 = never, else [1, 86400]
  camera_noise_depth_m: 0.0     # Gaussian depth noise (sigma, m)
  camera_noise_color: 0.0       # Gaussian color noise (sigma, 0..255)
  noise_seed: 1
  fault_injection:              # test hook: once after_rounds rounds completed since a world's reset, the next
    arm: ""                     # round moving this arm faults it halfway (drops its object, stays faulted
    after_rounds: 0             # until the world is reset); "" = off
elephant:
  wait_command_done: false      # true: wait_command_done() + a second connection per arm for stops
  poll_interval_s: 0.02
  full_scale_speed_deg_per_s: 108.0   # joint speed at speed argument 2000; calibrate on the real arm
  command_timeout_s: 10.0
  liveness_timeout_s: 0.3       # in a round: a controller silent this long is FAULTED, the other arm stopped
  # Per-arm controller address overriding the cell file's hardware host/port: "host" or "host:port"
  # (env EXS2D_ARM_GATEWAY_ELEPHANT_ARMS_LEFT_ADDRESS=192.168.1.21:5001).
  # arms:
  #   left:  {address: 192.168.1.21:5001}
  #   right: {address: 192.168.1.22:5001}
