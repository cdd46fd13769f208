#include "services/arm_gateway/backends/sim/test/sim_test_util.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "common/cell/cell_config.h"
#include "common/robot/inverse_kinematics.h"
#include "common/robot/pose_utils.h"
#include "common/robot/robot_model.h"
#include "common/status/status_macros.h"
#include "services/arm_gateway/backends/sim/sim_cell_config.h"

namespace exs2d::arm_gateway::sim::testing {

std::string SourcePath(const std::string& relative) {
  const char* root = std::getenv("EXS2D_SOURCE_DIR");
  return root != nullptr ? absl::StrCat(root, "/", relative) : relative;
}


std::vector<double> UprightJoints() { return {0.0, -M_PI / 2, 0.0, -M_PI / 2, 0.0, 0.0}; }
std::vector<double> ReadyJoints() { return {0.0, -M_PI / 2, M_PI / 2, -M_PI / 2, -M_PI / 2, 0.0}; }

absl::StatusOr<SimWorldConfig> DefaultCellConfig() {
  ASSIGN_OR_RETURN(cell::CellConfig cell, cell::LoadCellConfigFile(SourcePath("deploy/cells/sim_default.yaml")));
  ASSIGN_OR_RETURN(SimWorldConfig config, SimWorldConfigFromCell(cell));
  // Tests start upright, out of the camera's view; the cell's own home is the tool-down ready pose.
  for (SimArmSpec& arm : config.arms) arm.home_joints_rad = UprightJoints();
  return config;
}

SimObjectSpec MakeBlock(const std::string& id, double x_m, double y_m, double bottom_z_m, double size_m,
                        double mass_kg) {
  SimObjectSpec block;
  block.id = id;
  block.movable = true;
  SimBox box;
  box.size_m = Eigen::Vector3d::Constant(size_m);
  block.boxes.push_back(box);
  block.rgba = {1.0, 87.0 / 255.0, 89.0 / 255.0, 1.0};
  block.mass_kg = mass_kg;
  block.friction = 0.5;
  block.pose.position_m = Eigen::Vector3d(x_m, y_m, bottom_z_m + 0.5 * size_m);
  return block;
}

absl::StatusOr<std::vector<double>> TopDownIk(const SimWorldConfig& config, const std::string& arm,
                                              const Eigen::Vector3d& tip_world, double yaw_rad,
                                              const std::vector<double>& seed) {
  const SimArmSpec* spec = nullptr;
  for (const SimArmSpec& a : config.arms) {
    if (a.name == arm) spec = &a;
  }
  if (spec == nullptr) return absl::NotFoundError(arm);
  robot::RobotModelOptions options;
  options.base_link = spec->base_link;
  options.tool_frame = spec->tool_frame;
  ASSIGN_OR_RETURN(std::unique_ptr<robot::RobotModel> model,
                   robot::RobotModel::CreateFromUrdfString(spec->urdf_xml, options));
  ASSIGN_OR_RETURN(std::unique_ptr<robot::InverseKinematics> ik,
                   robot::InverseKinematics::Create(std::shared_ptr<const robot::RobotModel>(std::move(model))));
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.translation() = spec->base_pose.position_m;
  base.linear() = spec->base_pose.orientation.toRotationMatrix();
  const Eigen::Isometry3d target = base.inverse() * robot::TopDownToolPose(tip_world, yaw_rad);
  Eigen::VectorXd q0 = Eigen::Map<const Eigen::VectorXd>(seed.data(), static_cast<Eigen::Index>(seed.size()));
  // Elbow up: the other IK branch folds the upper arm down through the table near the base.
  const robot::RobotModel& robot_model = ik->model();
  auto elbow_up = [&robot_model](const Eigen::VectorXd& q) {
    auto shoulder = robot_model.LinkPose(q, "link2");
    auto elbow = robot_model.LinkPose(q, "link3");
    return shoulder.ok() && elbow.ok() && elbow->translation().z() > shoulder->translation().z();
  };
  ASSIGN_OR_RETURN(Eigen::VectorXd q, ik->Solve(target, q0, {}, elbow_up));
  return std::vector<double>(q.data(), q.data() + q.size());
}

absl::StatusOr<PickPlacePlan> MakePickPlace(const SimWorldConfig& config, const std::string& arm,
                                            const std::vector<double>& start, const Eigen::Vector3d& pick_tip,
                                            const Eigen::Vector3d& place_tip, const PickPlaceOptions& options) {
  const Eigen::Vector3d up(0.0, 0.0, options.approach_height_m);
  // Seeded from the tool-down ready pose: seeded from upright, IK may pick the wrist branch whose J4 sits
  // at its limit, and the descent then has to flip the wrist through the objects.
  ASSIGN_OR_RETURN(std::vector<double> above_pick,
                   TopDownIk(config, arm, pick_tip + up, options.pick_yaw_rad, ReadyJoints()));
  ASSIGN_OR_RETURN(std::vector<double> at_pick, TopDownIk(config, arm, pick_tip, options.pick_yaw_rad, above_pick));
  // Transit high: joint-space interpolation between two low poses far apart dips toward the table.
  const Eigen::Vector3d high(0.0, 0.0, std::max(options.transit_height_m, options.approach_height_m));
  ASSIGN_OR_RETURN(std::vector<double> high_pick,
                   TopDownIk(config, arm, Eigen::Vector3d(pick_tip.x(), pick_tip.y(), 0.0) + high,
                             options.pick_yaw_rad, above_pick));
  ASSIGN_OR_RETURN(std::vector<double> high_place,
                   TopDownIk(config, arm, Eigen::Vector3d(place_tip.x(), place_tip.y(), 0.0) + high,
                             options.place_yaw_rad, high_pick));
  ASSIGN_OR_RETURN(std::vector<double> above_place,
                   TopDownIk(config, arm, place_tip + up, options.place_yaw_rad, high_place));
  ASSIGN_OR_RETURN(std::vector<double> at_place, TopDownIk(config, arm, place_tip, options.place_yaw_rad, above_place));
  PickPlacePlan plan;
  plan.trajectory.arm = arm;
  const double segment = options.segment_s;
  double t = 0.0;
  auto add = [&](const std::vector<double>& q, double dt) {
    t += dt;
    plan.trajectory.waypoints.push_back({t, q});
  };
  add(start, 1e-3);
  add(above_pick, 1.5 * segment);
  add(at_pick, segment);
  add(at_pick, 0.3);  // dwell: the cup rests on the object when suction turns on
  plan.suction.push_back({t - 0.2, arm, true});
  add(above_pick, segment);
  add(high_pick, 0.5 * segment);
  add(high_place, 1.5 * segment);
  add(above_place, 0.5 * segment);
  add(at_place, segment);
  add(at_place, 0.3);
  plan.release_time_s = t - 0.2;
  plan.suction.push_back({plan.release_time_s, arm, false});
  add(above_place, segment);
  if (options.return_to_start) add(start, 1.5 * segment);
  return plan;
}

}  // namespace exs2d::arm_gateway::sim::testing
