// Typed, validated robot-cell configuration (docs/architecture.md §4), loaded from YAML
// (deploy/cells/*.yaml).
//
// The cell YAML is the single source of truth for the arm base poses, the workspace, the table and static
// obstacles, the camera pose and intrinsics, and each arm's controller address. Schema: see
// deploy/cells/sim_default.yaml (every key documented there).
//
// Frames and units: world frame = cell frame (origin on the table surface, z up); meters, radians, pixels.
// Quaternions are written [w, x, y, z] in YAML and normalized on load (a norm far from 1 is rejected).
// Relative paths (urdf) are resolved against the YAML file's directory (LoadCellConfigFile) or `base_dir`.
//
// Thread-safety: plain values; functions are pure.
//
// Every key is required except arms[].park_joints_deg, arms[].end_effector (default suction), obstacles, and
// a box's yaw_rad / quaternion_wxyz; unknown keys are rejected (a typo must not fall back to a default).
//
// Status codes: NOT_FOUND when the file cannot be read; INVALID_ARGUMENT for malformed YAML or any invalid
// value, with the key path and the reason (e.g. "arms[1].base.position_m: expected a list of 3 numbers").
#ifndef EXS2D_COMMON_CELL_CELL_CONFIG_H_
#define EXS2D_COMMON_CELL_CELL_CONFIG_H_

#include <cmath>
#include <string>
#include <vector>

#include "Eigen/Geometry"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/geometry/camera_intrinsics.h"

namespace exs2d::cell {

// Pro 630 controller endpoint (TCP text protocol) and suction output; ignored by the sim backend.
struct ArmHardwareConfig {
  std::string host;     // Non-empty.
  int port = 0;         // 1..65535.
  int suction_pin = 0;  // Digital output pin driving the suction valve, 0..63 (0..5 = base OUT1..OUT6);
                        // required with suction, refused with a parallel gripper.
};

// What an arm holds objects with (YAML `arms[].end_effector`, optional: absent = suction, today's tool).
// - suction: a cup at the tool frame; the Pro 630 driver switches it with set_digital_out(suction_pin).
// - parallel_gripper: two fingers closing along the tool frame's x axis (reference §1.6: the Pro 630
//   adaptive gripper); hardware.suction_pin is then not allowed (nothing uses it). The planners model the
//   open fingers as collision boxes (CellModel) and grasp across the object's narrow side, the finger tips
//   grasp_depth_m below its top.
enum class EndEffectorType { kSuction, kParallelGripper };

// How the Pro 630 controller drives the adaptive gripper (reference §1.6). The gripper's own mode is chosen
// once on the controller (`set_gripper_mode(1|0)` and a power cycle); the driver never switches it.
//   kIo     tool outputs 16/17: close = set_digital_out(16,1) + (17,0), open = (16,0) + (17,1), then both 0
//   kRs485  set_gripper_state(0 open | 1 close, speed) over the tool RS-485
enum class GripperInterface { kIo, kRs485 };

// Geometry and drive of a parallel gripper, meters and seconds. Frame: the tool frame (URDF tool_frame) sits
// at the centre between the two finger tips, z out of the gripper (toward the object), x the closing
// direction; the fingers extend finger_length_m back along -z from it.
struct ParallelGripperConfig {
  double stroke_m = 0.0;              // Widest opening between the finger pads, (0, 0.25].
  double finger_length_m = 0.0;       // Finger length along the tool z axis, (0, 0.2].
  double finger_width_m = 0.0;        // Finger pad width across the closing direction (tool y), (0, 0.1].
  double finger_thickness_m = 0.008;  // Finger thickness along the closing direction (tool x), YAML optional,
                                      // (0, 0.05]: the sim's finger pads and the planners' collision boxes.
  // While it holds an object the tool stays within this of pointing straight down (YAML optional
  // max_carry_tilt_deg, (0, 180], default 30, stored in rad): a friction grasp keeps its object upright.
  // The planners treat a tilt beyond it as a collision (robot::HeldObject::max_tool_tilt_rad).
  double max_carry_tilt_rad = 30.0 * M_PI / 180.0;
  double grasp_depth_m = 0.0;  // Finger tips this far below the object's top face at the grasp,
                               // (0, finger_length_m].
  GripperInterface interface = GripperInterface::kIo;  // YAML `interface: io | 485`.
  // Time the gripper is given to open or close fully before the arm moves on (the adaptive gripper reports no
  // state over port 5001, so the driver waits this long; YAML optional settle_s, (0, 10], default 1.0).
  double settle_s = 1.0;
  int speed_percent = 50;  // 485 mode: set_gripper_state's speed argument, 1..100 (YAML optional).
};

struct EndEffectorConfig {
  EndEffectorType type = EndEffectorType::kSuction;
  ParallelGripperConfig gripper;  // Meaningful only for kParallelGripper.

  bool is_parallel_gripper() const { return type == EndEffectorType::kParallelGripper; }
};

struct ArmConfig {
  std::string name;            // Unique, [a-z0-9_]+, e.g. "left".
  std::string urdf_path;       // Resolved path of the arm's URDF.
  std::string base_link = "base_link";  // Root of the arm's kinematic chain in the URDF (required in YAML).
  std::string tool_frame = "tool_tip";  // Tool frame link (required in YAML).
  Eigen::Isometry3d base_in_world = Eigen::Isometry3d::Identity();
  // Optional park pose, where the arm waits between tasks and out of the other's way (YAML park_joints_deg,
  // stored in rad; the proto's park_joint_positions_rad); empty when not given.
  std::vector<double> park_joints_rad;
  ArmHardwareConfig hardware;
  EndEffectorConfig end_effector;  // Optional in YAML; suction when absent.
};

struct WorkspaceConfig {
  double x_min_m = 0.0;
  double x_max_m = 0.0;
  double y_min_m = 0.0;
  double y_max_m = 0.0;
  double z_max_m = 0.0;          // Tallest object / heightmap ceiling above the table, > 0.
  double pixel_size_m = 0.003125;  // Heightmap resolution, > 0.

  // Heightmap size in pixels (Ravens convention: rows along y, columns along x).
  int heightmap_rows() const;
  int heightmap_cols() const;
  bool Contains(double x_m, double y_m) const;
};

// Where the tool tip may ever be (docs/architecture.md §7 safety): the workspace rectangle grown by `margin_xy_m` in x and y,
// z (world) within [z_min_m, z_max_m]. One definition for the coordinator (planning) and the arm gateway
// (refusal); see common/cell/safety_envelope.h. YAML key `safety_envelope:`.
struct SafetyEnvelope {
  double margin_xy_m = 0.25;  // >= 0.
  double z_min_m = -0.005;    // Slightly below the table: a suction cup pressed onto it.
  double z_max_m = 1.0;       // > z_min_m.
};

struct BoxConfig {
  std::string name;
  Eigen::Isometry3d pose_in_world = Eigen::Isometry3d::Identity();  // Box centre.
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();                 // Full extents, > 0.
};

// How the hardware cell reads its camera (YAML `camera.driver:`, optional; services/arm_gateway/camera/). The sim
// backend renders its own frames and ignores this block. `type` picks the implementation by name:
//   "v4l2"          OpenCV VideoCapture on a colour and a depth (Z16) video device; depth registered into colour
//   "librealsense"  Intel RealSense SDK (only when librealsense2 was found at configure time)
//   "replay"        a recorded session folder (services/arm_gateway/camera/README.md gives its layout)
// "" (no driver block): the hardware backend's Capture is FAILED_PRECONDITION naming camera.driver.
struct CameraDriverConfig {
  std::string type;
  // v4l2: devices (e.g. /dev/video4 colour, /dev/video2 depth).
  std::string color_device;
  std::string depth_device;
  // v4l2: the depth stream's own pinhole (depth_min/max unused) and the depth optical frame's pose in the colour
  // optical frame (the depth-to-colour extrinsic).
  geometry::CameraIntrinsics depth_intrinsics;
  Eigen::Isometry3d depth_in_color = Eigen::Isometry3d::Identity();
  double depth_scale_m = 0.001;  // v4l2: meters per Z16 unit, > 0.
  int median_frames = 1;         // v4l2: temporal median of the depth over this many frames, 1..15.
  double max_frame_age_s = 0.5;  // v4l2: an older newest frame is stale (UNAVAILABLE), > 0.
  std::string serial;            // librealsense: device serial number; "" = the first device.
  std::string replay_folder;     // replay: the session folder (resolved against the YAML's directory).
  bool replay_loop = true;       // replay: after the last frame start again (false: UNAVAILABLE at the end).
  std::string record_folder;     // any type: also write every captured frame to this session folder; "" = off.
};

struct CameraConfig {
  // Optical frame (x right, y down, z along the view) in the world frame.
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // Unit.
  geometry::CameraIntrinsics intrinsics;
  CameraDriverConfig driver;  // Optional `driver:` block; type "" when absent.

  Eigen::Isometry3d camera_in_world() const;
};

struct CellConfig {
  std::string name;
  std::string source_path;  // File it was loaded from (empty for ParseCellConfig).
  std::vector<ArmConfig> arms;  // At least one; the dual-arm cell has "left" and "right".
  WorkspaceConfig workspace;
  SafetyEnvelope safety_envelope;
  BoxConfig table;               // Named "table".
  std::vector<BoxConfig> obstacles;
  CameraConfig camera;

  // nullptr when no arm has that name.
  const ArmConfig* FindArm(absl::string_view arm_name) const;
};

absl::StatusOr<CellConfig> LoadCellConfigFile(const std::string& path);
absl::StatusOr<CellConfig> ParseCellConfig(absl::string_view yaml_text, const std::string& base_dir);

}  // namespace exs2d::cell

#endif  // EXS2D_COMMON_CELL_CELL_CONFIG_H_
