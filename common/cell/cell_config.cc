#include "common/cell/cell_config.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/status/status_macros.h"
#include "yaml-cpp/yaml.h"

namespace exs2d::cell {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

absl::Status Invalid(const std::string& path, absl::string_view reason) {
  return absl::InvalidArgumentError(absl::StrCat(path, ": ", reason));
}

std::string Child(const std::string& path, absl::string_view key) {
  return path.empty() ? std::string(key) : absl::StrCat(path, ".", key);
}

// Rejects keys outside `allowed`: a typo must not silently fall back to a default.
absl::Status CheckKeys(const YAML::Node& node, const std::string& path, const std::set<std::string>& allowed) {
  for (const auto& entry : node) {
    const std::string key = entry.first.as<std::string>();
    if (allowed.count(key) == 0) {
      return Invalid(Child(path, key),
                     absl::StrCat("unknown key (expected one of: ", absl::StrJoin(allowed, ", "), ")"));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<YAML::Node> RequireMap(const YAML::Node& parent, const std::string& parent_path,
                                      const std::string& key) {
  const std::string path = Child(parent_path, key);
  const YAML::Node node = parent[key];
  if (!node.IsDefined() || node.IsNull()) return Invalid(path, "missing");
  if (!node.IsMap()) return Invalid(path, "expected a mapping");
  return node;
}

absl::StatusOr<double> ParseDouble(const YAML::Node& node, const std::string& path) {
  if (!node.IsDefined() || node.IsNull()) return Invalid(path, "missing");
  if (!node.IsScalar()) return Invalid(path, "expected a number");
  double value = 0.0;
  if (!YAML::convert<double>::decode(node, value) || !std::isfinite(value)) {
    return Invalid(path, absl::StrCat("expected a finite number, got '", node.Scalar(), "'"));
  }
  return value;
}

absl::StatusOr<double> RequireDouble(const YAML::Node& parent, const std::string& parent_path,
                                     const std::string& key) {
  return ParseDouble(parent[key], Child(parent_path, key));
}

absl::StatusOr<int> RequireInt(const YAML::Node& parent, const std::string& parent_path, const std::string& key) {
  const std::string path = Child(parent_path, key);
  const YAML::Node node = parent[key];
  if (!node.IsDefined() || node.IsNull()) return Invalid(path, "missing");
  int value = 0;
  if (!node.IsScalar() || !YAML::convert<int>::decode(node, value)) {
    return Invalid(path, absl::StrCat("expected an integer, got '", node.IsScalar() ? node.Scalar() : "?", "'"));
  }
  return value;
}

absl::StatusOr<std::string> RequireString(const YAML::Node& parent, const std::string& parent_path,
                                          const std::string& key) {
  const std::string path = Child(parent_path, key);
  const YAML::Node node = parent[key];
  if (!node.IsDefined() || node.IsNull()) return Invalid(path, "missing");
  if (!node.IsScalar()) return Invalid(path, "expected a string");
  if (node.Scalar().empty()) return Invalid(path, "must not be empty");
  return node.Scalar();
}

absl::StatusOr<std::vector<double>> RequireNumbers(const YAML::Node& parent, const std::string& parent_path,
                                                   const std::string& key, int count) {
  const std::string path = Child(parent_path, key);
  const YAML::Node node = parent[key];
  if (!node.IsDefined() || node.IsNull()) return Invalid(path, "missing");
  if (!node.IsSequence() || (count > 0 && static_cast<int>(node.size()) != count)) {
    return Invalid(path, count > 0 ? absl::StrCat("expected a list of ", count, " numbers")
                                   : std::string("expected a list of numbers"));
  }
  std::vector<double> values;
  for (size_t i = 0; i < node.size(); ++i) {
    ASSIGN_OR_RETURN(double value, ParseDouble(node[i], absl::StrCat(path, "[", i, "]")));
    values.push_back(value);
  }
  return values;
}

absl::StatusOr<Eigen::Vector3d> RequireVector3(const YAML::Node& parent, const std::string& parent_path,
                                               const std::string& key) {
  ASSIGN_OR_RETURN(std::vector<double> values, RequireNumbers(parent, parent_path, key, 3));
  return Eigen::Vector3d(values[0], values[1], values[2]);
}

// [min, max] with min < max.
absl::StatusOr<std::pair<double, double>> RequireRange(const YAML::Node& parent, const std::string& parent_path,
                                                       const std::string& key) {
  ASSIGN_OR_RETURN(std::vector<double> values, RequireNumbers(parent, parent_path, key, 2));
  if (!(values[0] < values[1])) {
    return Invalid(Child(parent_path, key), absl::StrCat("expected [min, max] with min < max, got [", values[0],
                                                         ", ", values[1], "]"));
  }
  return std::make_pair(values[0], values[1]);
}

absl::StatusOr<Eigen::Quaterniond> RequireQuaternion(const YAML::Node& parent, const std::string& parent_path,
                                                     const std::string& key) {
  ASSIGN_OR_RETURN(std::vector<double> wxyz, RequireNumbers(parent, parent_path, key, 4));
  const Eigen::Quaterniond q(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
  // Hand-written quaternions carry rounding; a norm far from 1 is a mistake, not rounding.
  if (std::abs(q.norm() - 1.0) > 1e-3) {
    return Invalid(Child(parent_path, key), absl::StrCat("expected a unit quaternion [w, x, y, z], norm is ",
                                                         q.norm()));
  }
  return q.normalized();
}

Eigen::Isometry3d PoseFrom(const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = position;
  pose.linear() = orientation.toRotationMatrix();
  return pose;
}

// position_m plus exactly one of yaw_rad / quaternion_wxyz (yaw_rad optional when `yaw_optional`).
absl::StatusOr<Eigen::Quaterniond> ParseOrientation(const YAML::Node& node, const std::string& path,
                                                    bool yaw_optional) {
  const bool has_yaw = node["yaw_rad"].IsDefined();
  const bool has_quaternion = node["quaternion_wxyz"].IsDefined();
  if (has_yaw && has_quaternion) return Invalid(path, "give either yaw_rad or quaternion_wxyz, not both");
  if (has_quaternion) return RequireQuaternion(node, path, "quaternion_wxyz");
  if (!has_yaw) {
    if (yaw_optional) return Eigen::Quaterniond::Identity();
    return Invalid(Child(path, "yaw_rad"), "missing (or give quaternion_wxyz)");
  }
  ASSIGN_OR_RETURN(double yaw, RequireDouble(node, path, "yaw_rad"));
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
}

absl::StatusOr<BoxConfig> ParseBox(const YAML::Node& node, const std::string& path, bool named) {
  if (!node.IsMap()) return Invalid(path, "expected a mapping");
  std::set<std::string> keys = {"center_m", "size_m", "yaw_rad", "quaternion_wxyz"};
  if (named) keys.insert("name");
  RETURN_IF_ERROR(CheckKeys(node, path, keys));
  BoxConfig box;
  if (named) {
    ASSIGN_OR_RETURN(box.name, RequireString(node, path, "name"));
  } else {
    box.name = "table";
  }
  ASSIGN_OR_RETURN(Eigen::Vector3d center, RequireVector3(node, path, "center_m"));
  ASSIGN_OR_RETURN(box.size_m, RequireVector3(node, path, "size_m"));
  if (!(box.size_m.array() > 0.0).all()) return Invalid(Child(path, "size_m"), "every size must be > 0");
  ASSIGN_OR_RETURN(Eigen::Quaterniond orientation, ParseOrientation(node, path, /*yaw_optional=*/true));
  box.pose_in_world = PoseFrom(center, orientation);
  return box;
}

bool IsValidArmName(const std::string& name) {
  if (name.empty()) return false;
  for (char c : name) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  }
  return true;
}

std::string ResolvePath(const std::string& path, const std::string& base_dir) {
  const std::filesystem::path p(path);
  return p.is_absolute() || base_dir.empty() ? path : (std::filesystem::path(base_dir) / p).lexically_normal().string();
}

// camera.driver (see CameraDriverConfig): only the keys of the chosen type are allowed.
absl::StatusOr<CameraDriverConfig> ParseCameraDriver(const YAML::Node& node, const std::string& path,
                                                     const std::string& base_dir) {
  if (!node.IsMap()) return Invalid(path, "expected a mapping");
  CameraDriverConfig driver;
  ASSIGN_OR_RETURN(driver.type, RequireString(node, path, "type"));
  if (driver.type == "v4l2") {
    RETURN_IF_ERROR(CheckKeys(node, path,
                              {"type", "color_device", "depth_device", "depth_intrinsics", "depth_to_color",
                               "depth_scale_m", "median_frames", "max_frame_age_s", "record_folder"}));
    ASSIGN_OR_RETURN(driver.color_device, RequireString(node, path, "color_device"));
    ASSIGN_OR_RETURN(driver.depth_device, RequireString(node, path, "depth_device"));
    const std::string k_path = Child(path, "depth_intrinsics");
    ASSIGN_OR_RETURN(YAML::Node k, RequireMap(node, path, "depth_intrinsics"));
    RETURN_IF_ERROR(CheckKeys(k, k_path, {"width_px", "height_px", "fx_px", "fy_px", "cx_px", "cy_px"}));
    geometry::CameraIntrinsics& depth = driver.depth_intrinsics;
    ASSIGN_OR_RETURN(depth.width_px, RequireInt(k, k_path, "width_px"));
    ASSIGN_OR_RETURN(depth.height_px, RequireInt(k, k_path, "height_px"));
    if (depth.width_px <= 0) return Invalid(Child(k_path, "width_px"), "must be > 0");
    if (depth.height_px <= 0) return Invalid(Child(k_path, "height_px"), "must be > 0");
    ASSIGN_OR_RETURN(depth.fx_px, RequireDouble(k, k_path, "fx_px"));
    ASSIGN_OR_RETURN(depth.fy_px, RequireDouble(k, k_path, "fy_px"));
    if (!(depth.fx_px > 0.0)) return Invalid(Child(k_path, "fx_px"), "must be > 0");
    if (!(depth.fy_px > 0.0)) return Invalid(Child(k_path, "fy_px"), "must be > 0");
    ASSIGN_OR_RETURN(depth.cx_px, RequireDouble(k, k_path, "cx_px"));
    ASSIGN_OR_RETURN(depth.cy_px, RequireDouble(k, k_path, "cy_px"));
    const std::string e_path = Child(path, "depth_to_color");
    ASSIGN_OR_RETURN(YAML::Node extrinsic, RequireMap(node, path, "depth_to_color"));
    RETURN_IF_ERROR(CheckKeys(extrinsic, e_path, {"position_m", "quaternion_wxyz"}));
    ASSIGN_OR_RETURN(Eigen::Vector3d position, RequireVector3(extrinsic, e_path, "position_m"));
    ASSIGN_OR_RETURN(Eigen::Quaterniond orientation, RequireQuaternion(extrinsic, e_path, "quaternion_wxyz"));
    driver.depth_in_color = PoseFrom(position, orientation);
    ASSIGN_OR_RETURN(driver.depth_scale_m, RequireDouble(node, path, "depth_scale_m"));
    if (!(driver.depth_scale_m > 0.0)) return Invalid(Child(path, "depth_scale_m"), "must be > 0");
    if (node["median_frames"].IsDefined()) {
      ASSIGN_OR_RETURN(driver.median_frames, RequireInt(node, path, "median_frames"));
      if (driver.median_frames < 1 || driver.median_frames > 15) {
        return Invalid(Child(path, "median_frames"), absl::StrCat("must be in 1..15, got ", driver.median_frames));
      }
    }
    if (node["max_frame_age_s"].IsDefined()) {
      ASSIGN_OR_RETURN(driver.max_frame_age_s, RequireDouble(node, path, "max_frame_age_s"));
      if (!(driver.max_frame_age_s > 0.0)) return Invalid(Child(path, "max_frame_age_s"), "must be > 0");
    }
  } else if (driver.type == "librealsense") {
    RETURN_IF_ERROR(CheckKeys(node, path, {"type", "serial", "record_folder"}));
    if (node["serial"].IsDefined()) {
      ASSIGN_OR_RETURN(driver.serial, RequireString(node, path, "serial"));
    }
  } else if (driver.type == "replay") {
    RETURN_IF_ERROR(CheckKeys(node, path, {"type", "folder", "loop", "record_folder"}));
    ASSIGN_OR_RETURN(std::string folder, RequireString(node, path, "folder"));
    driver.replay_folder = ResolvePath(folder, base_dir);
    if (node["loop"].IsDefined()) {
      if (!node["loop"].IsScalar() || !YAML::convert<bool>::decode(node["loop"], driver.replay_loop)) {
        return Invalid(Child(path, "loop"), "expected true or false");
      }
    }
  } else {
    return Invalid(Child(path, "type"),
                   absl::StrCat("unknown camera driver '", driver.type, "' (known: v4l2, librealsense, replay)"));
  }
  if (node["record_folder"].IsDefined()) {
    ASSIGN_OR_RETURN(std::string folder, RequireString(node, path, "record_folder"));
    driver.record_folder = ResolvePath(folder, base_dir);
  }
  return driver;
}

// arms[].end_effector: `suction` / `parallel_gripper` as a scalar, or a mapping with `type:` and, for a
// parallel gripper, its geometry and interface (ParallelGripperConfig).
absl::StatusOr<EndEffectorConfig> ParseEndEffector(const YAML::Node& node, const std::string& path) {
  EndEffectorConfig effector;
  std::string type;
  if (node.IsScalar()) {
    type = node.Scalar();
  } else if (node.IsMap()) {
    ASSIGN_OR_RETURN(type, RequireString(node, path, "type"));
  } else {
    return Invalid(path, "expected suction, parallel_gripper or a mapping with type:");
  }
  if (type == "suction") {
    if (node.IsMap()) RETURN_IF_ERROR(CheckKeys(node, path, {"type"}));
    return effector;
  }
  if (type != "parallel_gripper") {
    return Invalid(node.IsMap() ? Child(path, "type") : path,
                   absl::StrCat("unknown end effector '", type, "' (known: suction, parallel_gripper)"));
  }
  effector.type = EndEffectorType::kParallelGripper;
  if (!node.IsMap())
    return Invalid(Child(path, "stroke_m"), "missing (a parallel_gripper needs its geometry)");
  RETURN_IF_ERROR(
      CheckKeys(node, path,
                {"type", "stroke_m", "finger_length_m", "finger_width_m", "finger_thickness_m",
                 "grasp_depth_m", "max_carry_tilt_deg", "interface", "settle_s", "speed_percent"}));
  ParallelGripperConfig& gripper = effector.gripper;
  auto bounded = [&](const std::string& key, double upper, double* out) -> absl::Status {
    ASSIGN_OR_RETURN(*out, RequireDouble(node, path, key));
    if (!(*out > 0.0 && *out <= upper)) {
      return Invalid(Child(path, key), absl::StrCat("must be in (0, ", upper, "], got ", *out));
    }
    return absl::OkStatus();
  };
  RETURN_IF_ERROR(bounded("stroke_m", 0.25, &gripper.stroke_m));
  RETURN_IF_ERROR(bounded("finger_length_m", 0.2, &gripper.finger_length_m));
  RETURN_IF_ERROR(bounded("finger_width_m", 0.1, &gripper.finger_width_m));
  if (node["finger_thickness_m"].IsDefined()) {
    RETURN_IF_ERROR(bounded("finger_thickness_m", 0.05, &gripper.finger_thickness_m));
  }
  if (node["max_carry_tilt_deg"].IsDefined()) {
    double degrees = 0.0;
    RETURN_IF_ERROR(bounded("max_carry_tilt_deg", 180.0, &degrees));
    gripper.max_carry_tilt_rad = degrees * M_PI / 180.0;
  }
  RETURN_IF_ERROR(bounded("grasp_depth_m", gripper.finger_length_m, &gripper.grasp_depth_m));
  ASSIGN_OR_RETURN(std::string interface, RequireString(node, path, "interface"));
  if (interface == "io") {
    gripper.interface = GripperInterface::kIo;
  } else if (interface == "485") {
    gripper.interface = GripperInterface::kRs485;
  } else {
    return Invalid(Child(path, "interface"), absl::StrCat("must be io or 485, got '", interface, "'"));
  }
  if (node["settle_s"].IsDefined()) RETURN_IF_ERROR(bounded("settle_s", 10.0, &gripper.settle_s));
  if (node["speed_percent"].IsDefined()) {
    ASSIGN_OR_RETURN(gripper.speed_percent, RequireInt(node, path, "speed_percent"));
    if (gripper.speed_percent < 1 || gripper.speed_percent > 100) {
      return Invalid(Child(path, "speed_percent"),
                     absl::StrCat("must be in 1..100, got ", gripper.speed_percent));
    }
  }
  return effector;
}

absl::StatusOr<ArmConfig> ParseArm(const YAML::Node& node, const std::string& path, const std::string& base_dir) {
  if (!node.IsMap()) return Invalid(path, "expected a mapping");
  // The park pose had another name before 2026-12-25; a file that still uses it is told the new one rather
  // than "unknown key".
  if (node["home_joints_deg"].IsDefined()) {
    return Invalid(Child(path, "home_joints_deg"), "renamed park_joints_deg (the arm's park pose)");
  }
  RETURN_IF_ERROR(CheckKeys(
      node, path,
      {"name", "urdf", "base_link", "tool_frame", "base", "park_joints_deg", "hardware", "end_effector"}));
  ArmConfig arm;
  ASSIGN_OR_RETURN(arm.name, RequireString(node, path, "name"));
  if (!IsValidArmName(arm.name)) {
    return Invalid(Child(path, "name"), absl::StrCat("'", arm.name, "' must match [a-z0-9_]+"));
  }
  ASSIGN_OR_RETURN(std::string urdf, RequireString(node, path, "urdf"));
  const std::filesystem::path urdf_path(urdf);
  arm.urdf_path = urdf_path.is_absolute() || base_dir.empty()
                      ? urdf
                      : (std::filesystem::path(base_dir) / urdf_path).lexically_normal().string();
  ASSIGN_OR_RETURN(arm.base_link, RequireString(node, path, "base_link"));
  ASSIGN_OR_RETURN(arm.tool_frame, RequireString(node, path, "tool_frame"));

  const std::string base_path = Child(path, "base");
  ASSIGN_OR_RETURN(YAML::Node base, RequireMap(node, path, "base"));
  RETURN_IF_ERROR(CheckKeys(base, base_path, {"position_m", "yaw_rad", "quaternion_wxyz"}));
  ASSIGN_OR_RETURN(Eigen::Vector3d position, RequireVector3(base, base_path, "position_m"));
  ASSIGN_OR_RETURN(Eigen::Quaterniond orientation, ParseOrientation(base, base_path, /*yaw_optional=*/false));
  arm.base_in_world = PoseFrom(position, orientation);

  if (node["park_joints_deg"].IsDefined()) {
    ASSIGN_OR_RETURN(std::vector<double> park, RequireNumbers(node, path, "park_joints_deg", 0));
    if (park.empty()) return Invalid(Child(path, "park_joints_deg"), "must not be empty when given");
    for (double value : park) arm.park_joints_rad.push_back(value * kDeg);
  }

  if (node["end_effector"].IsDefined()) {
    ASSIGN_OR_RETURN(arm.end_effector, ParseEndEffector(node["end_effector"], Child(path, "end_effector")));
  }
  const bool suction = !arm.end_effector.is_parallel_gripper();

  const std::string hardware_path = Child(path, "hardware");
  ASSIGN_OR_RETURN(YAML::Node hardware, RequireMap(node, path, "hardware"));
  if (!suction && hardware["suction_pin"].IsDefined()) {
    return Invalid(Child(hardware_path, "suction_pin"), "not used with a parallel_gripper end effector");
  }
  RETURN_IF_ERROR(CheckKeys(hardware, hardware_path, {"host", "port", "suction_pin"}));
  ASSIGN_OR_RETURN(arm.hardware.host, RequireString(hardware, hardware_path, "host"));
  ASSIGN_OR_RETURN(arm.hardware.port, RequireInt(hardware, hardware_path, "port"));
  if (arm.hardware.port < 1 || arm.hardware.port > 65535) {
    return Invalid(Child(hardware_path, "port"), absl::StrCat("must be in 1..65535, got ", arm.hardware.port));
  }
  if (!suction) return arm;
  ASSIGN_OR_RETURN(arm.hardware.suction_pin, RequireInt(hardware, hardware_path, "suction_pin"));
  if (arm.hardware.suction_pin < 0 || arm.hardware.suction_pin > 63) {
    return Invalid(Child(hardware_path, "suction_pin"),
                   absl::StrCat("must be in 0..63, got ", arm.hardware.suction_pin));
  }
  return arm;
}

absl::StatusOr<CellConfig> ParseRoot(const YAML::Node& root, const std::string& base_dir) {
  if (!root.IsMap()) return Invalid("cell", "the document must be a mapping");
  RETURN_IF_ERROR(
      CheckKeys(root, "", {"name", "arms", "workspace", "safety_envelope", "table", "obstacles", "camera"}));
  CellConfig config;
  ASSIGN_OR_RETURN(config.name, RequireString(root, "", "name"));

  const YAML::Node arms = root["arms"];
  if (!arms.IsDefined() || arms.IsNull()) return Invalid("arms", "missing");
  if (!arms.IsSequence() || arms.size() == 0) return Invalid("arms", "expected a non-empty list of arms");
  std::set<std::string> arm_names;
  for (size_t i = 0; i < arms.size(); ++i) {
    const std::string path = absl::StrCat("arms[", i, "]");
    ASSIGN_OR_RETURN(ArmConfig arm, ParseArm(arms[i], path, base_dir));
    if (!arm_names.insert(arm.name).second) {
      return Invalid(Child(path, "name"), absl::StrCat("duplicate arm name '", arm.name, "'"));
    }
    config.arms.push_back(std::move(arm));
  }

  ASSIGN_OR_RETURN(YAML::Node workspace, RequireMap(root, "", "workspace"));
  RETURN_IF_ERROR(CheckKeys(workspace, "workspace", {"x_m", "y_m", "z_max_m", "pixel_size_m"}));
  ASSIGN_OR_RETURN(auto x_range, RequireRange(workspace, "workspace", "x_m"));
  ASSIGN_OR_RETURN(auto y_range, RequireRange(workspace, "workspace", "y_m"));
  config.workspace.x_min_m = x_range.first;
  config.workspace.x_max_m = x_range.second;
  config.workspace.y_min_m = y_range.first;
  config.workspace.y_max_m = y_range.second;
  ASSIGN_OR_RETURN(config.workspace.z_max_m, RequireDouble(workspace, "workspace", "z_max_m"));
  if (!(config.workspace.z_max_m > 0.0)) return Invalid("workspace.z_max_m", "must be > 0");
  ASSIGN_OR_RETURN(config.workspace.pixel_size_m, RequireDouble(workspace, "workspace", "pixel_size_m"));
  if (!(config.workspace.pixel_size_m > 0.0)) return Invalid("workspace.pixel_size_m", "must be > 0");

  ASSIGN_OR_RETURN(YAML::Node envelope, RequireMap(root, "", "safety_envelope"));
  RETURN_IF_ERROR(CheckKeys(envelope, "safety_envelope", {"margin_xy_m", "z_min_m", "z_max_m"}));
  SafetyEnvelope& safety = config.safety_envelope;
  ASSIGN_OR_RETURN(safety.margin_xy_m, RequireDouble(envelope, "safety_envelope", "margin_xy_m"));
  if (!(safety.margin_xy_m >= 0.0)) return Invalid("safety_envelope.margin_xy_m", "must be >= 0");
  ASSIGN_OR_RETURN(safety.z_min_m, RequireDouble(envelope, "safety_envelope", "z_min_m"));
  ASSIGN_OR_RETURN(safety.z_max_m, RequireDouble(envelope, "safety_envelope", "z_max_m"));
  if (!(safety.z_max_m > safety.z_min_m)) {
    return Invalid("safety_envelope.z_max_m", absl::StrCat("must be > safety_envelope.z_min_m (", safety.z_min_m,
                                                           "), got ", safety.z_max_m));
  }

  ASSIGN_OR_RETURN(YAML::Node table, RequireMap(root, "", "table"));
  ASSIGN_OR_RETURN(config.table, ParseBox(table, "table", /*named=*/false));

  const YAML::Node obstacles = root["obstacles"];
  if (obstacles.IsDefined() && !obstacles.IsNull()) {
    if (!obstacles.IsSequence()) return Invalid("obstacles", "expected a list (may be empty: [])");
    std::set<std::string> names = {"table"};
    for (size_t i = 0; i < obstacles.size(); ++i) {
      const std::string path = absl::StrCat("obstacles[", i, "]");
      ASSIGN_OR_RETURN(BoxConfig box, ParseBox(obstacles[i], path, /*named=*/true));
      if (!names.insert(box.name).second) {
        return Invalid(Child(path, "name"), absl::StrCat("duplicate obstacle name '", box.name, "'"));
      }
      config.obstacles.push_back(std::move(box));
    }
  }

  ASSIGN_OR_RETURN(YAML::Node camera, RequireMap(root, "", "camera"));
  RETURN_IF_ERROR(CheckKeys(camera, "camera",
                            {"position_m", "quaternion_wxyz", "width_px", "height_px", "fx_px", "fy_px", "cx_px",
                             "cy_px", "depth_range_m", "driver"}));
  ASSIGN_OR_RETURN(config.camera.position_m, RequireVector3(camera, "camera", "position_m"));
  ASSIGN_OR_RETURN(config.camera.orientation, RequireQuaternion(camera, "camera", "quaternion_wxyz"));
  geometry::CameraIntrinsics& intrinsics = config.camera.intrinsics;
  ASSIGN_OR_RETURN(intrinsics.width_px, RequireInt(camera, "camera", "width_px"));
  ASSIGN_OR_RETURN(intrinsics.height_px, RequireInt(camera, "camera", "height_px"));
  if (intrinsics.width_px <= 0) return Invalid("camera.width_px", "must be > 0");
  if (intrinsics.height_px <= 0) return Invalid("camera.height_px", "must be > 0");
  ASSIGN_OR_RETURN(intrinsics.fx_px, RequireDouble(camera, "camera", "fx_px"));
  ASSIGN_OR_RETURN(intrinsics.fy_px, RequireDouble(camera, "camera", "fy_px"));
  if (!(intrinsics.fx_px > 0.0)) return Invalid("camera.fx_px", "must be > 0");
  if (!(intrinsics.fy_px > 0.0)) return Invalid("camera.fy_px", "must be > 0");
  ASSIGN_OR_RETURN(intrinsics.cx_px, RequireDouble(camera, "camera", "cx_px"));
  ASSIGN_OR_RETURN(intrinsics.cy_px, RequireDouble(camera, "camera", "cy_px"));
  if (intrinsics.cx_px < 0.0 || intrinsics.cx_px > intrinsics.width_px) {
    return Invalid("camera.cx_px", "must lie within the image width");
  }
  if (intrinsics.cy_px < 0.0 || intrinsics.cy_px > intrinsics.height_px) {
    return Invalid("camera.cy_px", "must lie within the image height");
  }
  ASSIGN_OR_RETURN(auto depth_range, RequireRange(camera, "camera", "depth_range_m"));
  if (!(depth_range.first > 0.0)) return Invalid("camera.depth_range_m", "min must be > 0");
  intrinsics.depth_min_m = depth_range.first;
  intrinsics.depth_max_m = depth_range.second;
  if (camera["driver"].IsDefined()) {
    ASSIGN_OR_RETURN(config.camera.driver, ParseCameraDriver(camera["driver"], "camera.driver", base_dir));
  }
  return config;
}

}  // namespace

int WorkspaceConfig::heightmap_rows() const {
  return static_cast<int>(std::lround((y_max_m - y_min_m) / pixel_size_m));
}

int WorkspaceConfig::heightmap_cols() const {
  return static_cast<int>(std::lround((x_max_m - x_min_m) / pixel_size_m));
}

bool WorkspaceConfig::Contains(double x_m, double y_m) const {
  return x_m >= x_min_m && x_m <= x_max_m && y_m >= y_min_m && y_m <= y_max_m;
}

Eigen::Isometry3d CameraConfig::camera_in_world() const { return PoseFrom(position_m, orientation.normalized()); }

const ArmConfig* CellConfig::FindArm(absl::string_view arm_name) const {
  for (const ArmConfig& arm : arms) {
    if (arm.name == arm_name) return &arm;
  }
  return nullptr;
}

absl::StatusOr<CellConfig> ParseCellConfig(absl::string_view yaml_text, const std::string& base_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml_text));
  } catch (const YAML::Exception& e) {
    return absl::InvalidArgumentError(
        absl::StrCat("cell: malformed YAML at line ", e.mark.line + 1, ", column ", e.mark.column + 1, ": ", e.msg));
  }
  try {
    return ParseRoot(root, base_dir);
  } catch (const YAML::Exception& e) {
    // Conversions are checked before use; this is the safety net for anything yaml-cpp still throws.
    return absl::InvalidArgumentError(
        absl::StrCat("cell: invalid value at line ", e.mark.line + 1, ", column ", e.mark.column + 1, ": ", e.msg));
  }
}

absl::StatusOr<CellConfig> LoadCellConfigFile(const std::string& path) {
  std::ifstream file(path);
  if (!file) return absl::NotFoundError(absl::StrCat("cell config: cannot read file '", path, "'"));
  std::stringstream buffer;
  buffer << file.rdbuf();
  const std::string base_dir = std::filesystem::path(path).parent_path().string();
  absl::StatusOr<CellConfig> config = ParseCellConfig(buffer.str(), base_dir.empty() ? "." : base_dir);
  if (!config.ok()) {
    return absl::Status(config.status().code(), absl::StrCat(path, ": ", config.status().message()));
  }
  config->source_path = path;
  return config;
}

}  // namespace exs2d::cell
