#include "services/arm_gateway/backends/sim/sim_cell_config.h"

#include <fstream>
#include <sstream>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace exs2d::arm_gateway::sim {
namespace {

Pose ToPose(const Eigen::Isometry3d& iso) {
  Pose pose;
  pose.position_m = iso.translation();
  pose.orientation = Eigen::Quaterniond(iso.linear()).normalized();
  return pose;
}

SimBox ToBox(const cell::BoxConfig& box) {
  SimBox out;
  out.pose = ToPose(box.pose_in_world);
  out.size_m = box.size_m;
  return out;
}

}  // namespace

absl::StatusOr<SimWorldConfig> SimWorldConfigFromCell(const cell::CellConfig& cell, const SimCellOptions& options) {
  SimWorldConfig config;
  for (size_t i = 0; i < cell.arms.size(); ++i) {
    const cell::ArmConfig& arm = cell.arms[i];
    std::ifstream in(arm.urdf_path);
    if (!in) {
      return absl::NotFoundError(absl::StrCat("arms[", i, "].urdf: cannot read '", arm.urdf_path, "'"));
    }
    std::stringstream text;
    text << in.rdbuf();
    SimArmSpec spec;
    spec.name = arm.name;
    spec.urdf_xml = text.str();
    spec.base_link = arm.base_link;
    spec.tool_frame = arm.tool_frame;
    spec.base_pose = ToPose(arm.base_in_world);
    spec.park_joints_rad = arm.park_joints_rad;  // empty: SimWorld uses the middle of the joint limits
    if (arm.end_effector.is_parallel_gripper()) {
      const cell::ParallelGripperConfig& gripper = arm.end_effector.gripper;
      spec.has_parallel_gripper = true;
      spec.gripper.stroke_m = gripper.stroke_m;
      spec.gripper.finger_length_m = gripper.finger_length_m;
      spec.gripper.finger_width_m = gripper.finger_width_m;
      spec.gripper.finger_thickness_m = gripper.finger_thickness_m;
      spec.gripper.settle_s = gripper.settle_s;
    }
    config.arms.push_back(std::move(spec));
  }
  config.table = ToBox(cell.table);
  for (const cell::BoxConfig& box : cell.obstacles) config.obstacles.push_back({box.name, ToBox(box)});
  config.camera.pose.position_m = cell.camera.position_m;
  config.camera.pose.orientation = cell.camera.orientation.normalized();
  config.camera.intrinsics = cell.camera.intrinsics;  // depth_min_m / depth_max_m: the near and far planes
  config.camera.color_noise_stddev = options.color_noise_stddev;
  config.camera.depth_noise_stddev_m = options.depth_noise_stddev_m;
  config.physics = options.physics;
  return config;
}

}  // namespace exs2d::arm_gateway::sim
