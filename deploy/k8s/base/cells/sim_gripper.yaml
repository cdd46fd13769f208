# ExS2D simulated cell with PARALLEL GRIPPERS on both arms (issue 15 point 3): sim_default.yaml's geometry, each arm
# holding objects between two fingers by contact friction instead of a suction cup. The paper's real cell uses
# parallel grippers; services/arm_gateway/README.md (End effectors) says what each key does in the sim and on
# the Pro 630. Naming this file as the gateway's and the coordinator's cell is all it takes: the gateway
# reports each arm's end_effector (GetCellModel), the orchestrator sends it with every GroundSubtask, and the
# grounder grasps letters and kit pieces across a line chosen from their mask for this stroke, finger width
# and grasp depth (services/grounding/README.md, Parallel-gripper grasps).
#
# Frames and units: world frame = cell frame, origin on the table surface, z up; meters, radians.
# Quaternions are unit quaternions written [w, x, y, z].
# Relative paths (urdf) are resolved against the directory of this file.
# Schema and validation: common/cell/cell_config.h (a bad value or an unknown key is rejected, naming the key).
# Every key is required unless marked optional.
name: sim_gripper

arms:
  - name: left
    urdf: ../robots/pro630.urdf
    base_link: base_link        # root of the kinematic chain in the URDF
    tool_frame: tool_tip        # between the finger tips; tool z points out of the gripper, x the closing direction
    base:                       # pose of base_link in the world frame
      position_m: [0.0, 0.25, 0.0]
      yaw_rad: 0.0              # alternatively quaternion_wxyz: [w, x, y, z] (not both)
    park_joints_deg: [90, -130, 120, -80, -90, 0]   # park: swung outward, tool down, out of the camera's view of the workspace
    end_effector:
      type: parallel_gripper
      stroke_m: 0.07            # widest opening between the finger pads, (0, 0.25]; 4 cm blocks leave 1.5 cm a side
      finger_length_m: 0.04     # along the tool z axis, back from the tool frame (the finger tips), (0, 0.2]
      finger_width_m: 0.02      # pad width across the closing direction (tool y), (0, 0.1]
      grasp_depth_m: 0.015      # finger tips this far below the object's top face at the grasp, (0, finger_length_m]
      interface: io             # Pro 630 adaptive gripper mode (reference §1.6): io (tool OUT 16/17) or 485
      settle_s: 0.5             # time given to open or close fully (no state query exists), (0, 10]
    hardware:                   # used only by the Pro 630 driver (arm_gateway backend "elephant")
      host: 127.0.0.1
      port: 5001
  - name: right
    urdf: ../robots/pro630.urdf
    base_link: base_link
    tool_frame: tool_tip
    base:
      position_m: [0.0, -0.25, 0.0]
      yaw_rad: 0.0
    park_joints_deg: [-90, -130, 120, -80, -90, 0]  # park, mirrored
    end_effector:
      type: parallel_gripper
      stroke_m: 0.07
      finger_length_m: 0.04
      finger_width_m: 0.02
      grasp_depth_m: 0.015
      interface: io
      settle_s: 0.5
    hardware:
      host: 127.0.0.1
      port: 5002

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
# a tool pressed onto it). margin_xy_m >= 0, z_max_m > z_min_m.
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
