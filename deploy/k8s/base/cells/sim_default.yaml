# ExS2D default simulated cell (docs/architecture.md §4). This file is the single source of truth for the cell geometry:
# code takes it as input and never hard-codes any of these numbers.
#
# Frames and units: world frame = cell frame, origin on the table surface, z up; meters, radians.
# Quaternions are unit quaternions written [w, x, y, z].
# Relative paths (urdf) are resolved against the directory of this file.
# Schema and validation: common/cell/cell_config.h (a bad value or an unknown key is rejected, naming the key).
# Every key is required unless marked optional.
name: sim_default

arms:
  - name: left
    urdf: ../robots/pro630.urdf
    base_link: base_link        # root of the kinematic chain in the URDF
    tool_frame: tool_tip        # suction cup tip; tool z points out of the cup
    base:                       # pose of base_link in the world frame
      position_m: [0.0, 0.25, 0.0]
      yaw_rad: 0.0              # alternatively quaternion_wxyz: [w, x, y, z] (not both)
    park_joints_deg: [90, -130, 120, -80, -90, 0]   # park: swung outward, tool down, out of the camera's view of the workspace
    # Optional `end_effector:` (default `suction`: a cup at tool_frame). `parallel_gripper` is a mapping:
    #   {type: parallel_gripper, stroke_m, finger_length_m, finger_width_m, finger_thickness_m (optional, 0.008),
    #    grasp_depth_m, interface: io | 485, settle_s (optional, 1.0), speed_percent (optional, 50, 485 only)};
    #   hardware.suction_pin is then left out.
    # Every key and bound: deploy/cells/sim_gripper.yaml and services/arm_gateway/README.md (End effectors).
    hardware:                   # used only by the Pro 630 driver (arm_gateway backend "elephant")
      host: 127.0.0.1
      port: 5001
      suction_pin: 0            # base digital output driving the suction valve (0..5 = OUT1..OUT6)
  - name: right
    urdf: ../robots/pro630.urdf
    base_link: base_link
    tool_frame: tool_tip
    base:
      position_m: [0.0, -0.25, 0.0]
      yaw_rad: 0.0
    park_joints_deg: [-90, -130, 120, -80, -90, 0]  # park, mirrored
    hardware:
      host: 127.0.0.1
      port: 5002
      suction_pin: 0

# Region where objects are picked and placed (Ravens-style heightmap bounds).
# 0.35 m x 0.90 m at 0.003125 m/px = 112 x 288 px (rows along y, cols along x).
workspace:
  x_m: [0.14, 0.49]
  y_m: [-0.45, 0.45]
  z_max_m: 0.28                 # tallest object (and heightmap ceiling) above the table
  pixel_size_m: 0.003125

# Where the tool tip may ever be, for every planned waypoint and every executed one (the coordinator plans
# inside it, the arm gateway's safety layer refuses a trajectory that leaves it): the workspace rectangle
# grown by margin_xy_m in x and y, and world z within [z_min_m, z_max_m] (z_min_m slightly below the table:
# a suction cup pressed onto it). margin_xy_m >= 0, z_max_m > z_min_m.
safety_envelope:
  margin_xy_m: 0.25
  z_min_m: -0.005
  z_max_m: 1.0

# Table top at z = 0; the box lies below it and extends behind the arm bases.
table:
  center_m: [0.20, 0.0, -0.025]
  size_m: [1.10, 1.40, 0.05]

# Static boxes in the world frame (fixtures, walls, camera mast...). Each: name, center_m, size_m, optional yaw_rad.
obstacles: []

# Top-down RGB-D camera. Pose of the optical frame (x right, y down, z along the view) in the world frame.
# Looking straight down: optical z = world -z, image columns along world -y, image rows along world -x.
camera:
  position_m: [0.315, 0.0, 0.90]
  quaternion_wxyz: [0.0, 0.7071067811865476, -0.7071067811865476, 0.0]
  width_px: 640
  height_px: 480
  fx_px: 450.0
  fy_px: 450.0
  cx_px: 320.0
  cy_px: 240.0
  depth_range_m: [0.01, 10.0]
  # Optional `driver:` block: how a hardware cell reads this camera (the sim renders its own frames and ignores
  # it). type v4l2 (color_device, depth_device, depth_intrinsics, depth_to_color, depth_scale_m, median_frames,
  # max_frame_age_s), librealsense (serial) or replay (folder, loop); any type: record_folder. Example and every
  # key: deploy/cells/pro630_lab.yaml and services/arm_gateway/camera/README.md.
