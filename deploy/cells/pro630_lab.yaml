# ExS2D lab cell: two real Elephant Robotics myCobot Pro 630 arms (RoboFlow controller, TCP text protocol on
# port 5001 each), same geometry as sim_default.yaml.
#
# The controller addresses below are PLACEHOLDERS (127.0.0.1): for the lab they are overridden by the arm
# gateway's configuration / environment (each arm has its own controller IP, normally port 5001). Measure
# the base poses and the camera pose on the real bench and update them here: this file is the single source
# of truth for the cell geometry.
#
# Frames and units: world frame = cell frame, origin on the table surface, z up; meters, radians.
# Quaternions are [w, x, y, z]. Relative paths are resolved against this file's directory.
# Schema: deploy/cells/sim_default.yaml and common/cell/cell_config.h.
name: pro630_lab

arms:
  - name: left
    urdf: ../robots/pro630.urdf
    base_link: base_link
    tool_frame: tool_tip
    base:
      position_m: [0.0, 0.25, 0.0]
      yaw_rad: 0.0
    park_joints_deg: [90, -130, 120, -80, -90, 0]   # park: swung outward, tool down, out of the camera's view of the workspace
    hardware:
      host: 127.0.0.1      # overridden for the lab: the left controller's IP
      port: 5001
      suction_pin: 0       # base OUT1 drives the suction valve
  - name: right
    urdf: ../robots/pro630.urdf
    base_link: base_link
    tool_frame: tool_tip
    base:
      position_m: [0.0, -0.25, 0.0]
      yaw_rad: 0.0
    park_joints_deg: [-90, -130, 120, -80, -90, 0]  # park, mirrored
    hardware:
      host: 127.0.0.1      # overridden for the lab: the right controller's IP
      port: 5002           # distinct so both can be faked on one host; real controllers listen on 5001
      suction_pin: 0

workspace:
  x_m: [0.14, 0.49]
  y_m: [-0.45, 0.45]
  z_max_m: 0.28
  pixel_size_m: 0.003125

safety_envelope:               # tool-tip envelope (see sim_default.yaml)
  margin_xy_m: 0.25
  z_min_m: -0.005
  z_max_m: 1.0

table:
  center_m: [0.20, 0.0, -0.025]
  size_m: [1.10, 1.40, 0.05]

obstacles: []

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
  # How the gateway reads the camera (services/arm_gateway/camera/README.md). The paper's D455 over plain V4L2:
  # colour and depth (Z16) are two video devices (`v4l2-ctl --list-devices`). The depth intrinsics and the
  # depth-to-colour extrinsic below are PLACEHOLDERS: take yours from the camera (`rs-enumerate-devices -c` with
  # librealsense, or exs2d_calibrate). With librealsense2 installed, `type: librealsense` uses the SDK's own.
  # Replay a recorded session instead: `driver: {type: replay, folder: <session folder>}`.
  driver:
    type: v4l2
    color_device: /dev/video4
    depth_device: /dev/video0
    depth_intrinsics: {width_px: 640, height_px: 480, fx_px: 390.0, fy_px: 390.0, cx_px: 320.0, cy_px: 240.0}
    depth_to_color: {position_m: [-0.059, 0.0, 0.0], quaternion_wxyz: [1.0, 0.0, 0.0, 0.0]}
    depth_scale_m: 0.001
    median_frames: 3
    max_frame_age_s: 0.5
