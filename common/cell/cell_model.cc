#include "common/cell/cell_model.h"

#include <algorithm>
#include <set>
#include <utility>

#include "absl/strings/str_cat.h"
#include "common/cell/safety_envelope.h"
#include "common/robot/pose_utils.h"
#include "common/status/status_macros.h"

namespace exs2d::cell {
namespace {

absl::Status WithArmPrefix(const absl::Status& status, const std::string& arm_name) {
  return absl::Status(status.code(), absl::StrCat("arm '", arm_name, "': ", status.message()));
}

robot::BoxObstacle ToObstacle(const BoxConfig& box) {
  robot::BoxObstacle obstacle;
  obstacle.name = box.name;
  obstacle.pose_in_world = box.pose_in_world;
  obstacle.size_m = box.size_m;
  return obstacle;
}

}  // namespace

Eigen::Isometry3d CellArm::ToolPoseInWorld(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  return base_in_world * robot->ToolPose(q);
}

absl::StatusOr<Eigen::VectorXd> CellArm::SolveIkInWorld(const Eigen::Isometry3d& tool_in_world,
                                                        const Eigen::VectorXd& primary_seed,
                                                        const std::vector<Eigen::VectorXd>& extra_seeds,
                                                        const robot::IkAcceptFn& accept) const {
  return ik->Solve(base_in_world.inverse() * tool_in_world, primary_seed, extra_seeds, accept);
}

std::vector<robot::ArmCollisionOptions::ToolBox> FingerBoxes(const ParallelGripperConfig& gripper) {
  std::vector<robot::ArmCollisionOptions::ToolBox> fingers;
  for (const double side : {-1.0, 1.0}) {
    robot::ArmCollisionOptions::ToolBox finger;
    finger.name = side < 0 ? "finger_neg_x" : "finger_pos_x";
    finger.size_m =
        Eigen::Vector3d(gripper.finger_thickness_m, gripper.finger_width_m, gripper.finger_length_m);
    finger.in_tool = Eigen::Isometry3d::Identity();
    finger.in_tool.translation() =
        Eigen::Vector3d(side * (0.5 * gripper.stroke_m + 0.5 * gripper.finger_thickness_m), 0.0,
                        -0.5 * gripper.finger_length_m);
    fingers.push_back(std::move(finger));
  }
  return fingers;
}

absl::StatusOr<std::unique_ptr<CellModel>> CellModel::Create(const CellConfig& config,
                                                            const CellModelOptions& options) {
  if (config.arms.empty()) return absl::InvalidArgumentError("arms: the cell has no arm");
  auto model = std::unique_ptr<CellModel>(new CellModel());
  model->config_ = config;
  for (const ArmConfig& arm_config : config.arms) {
    robot::RobotModelOptions robot_options;
    robot_options.base_link = arm_config.base_link;
    robot_options.tool_frame = arm_config.tool_frame;
    absl::StatusOr<std::unique_ptr<robot::RobotModel>> robot =
        robot::RobotModel::CreateFromUrdfFile(arm_config.urdf_path, robot_options);
    if (!robot.ok()) return WithArmPrefix(robot.status(), arm_config.name);
    CellArm arm;
    arm.name = arm_config.name;
    arm.base_in_world = arm_config.base_in_world;
    arm.robot = std::move(robot).value();
    absl::StatusOr<std::unique_ptr<robot::InverseKinematics>> ik =
        robot::InverseKinematics::Create(arm.robot, options.ik);
    if (!ik.ok()) return WithArmPrefix(ik.status(), arm_config.name);
    arm.ik = std::move(ik).value();
    robot::ArmCollisionOptions collision_options = options.collision;
    if (arm_config.end_effector.is_parallel_gripper()) {
      for (robot::ArmCollisionOptions::ToolBox& finger : FingerBoxes(arm_config.end_effector.gripper)) {
        collision_options.tool_boxes.push_back(std::move(finger));
      }
    }
    absl::StatusOr<std::unique_ptr<robot::ArmCollisionModel>> collision =
        robot::ArmCollisionModel::Create(arm.robot, collision_options);
    if (!collision.ok()) return WithArmPrefix(collision.status(), arm_config.name);
    arm.collision = std::move(collision).value();
    arm.end_effector = arm_config.end_effector;
    if (arm_config.park_joints_rad.empty()) {
      arm.park_joints = (arm.robot->lower_limits() + arm.robot->upper_limits()) / 2.0;
    } else {
      arm.park_joints = Eigen::Map<const Eigen::VectorXd>(
          arm_config.park_joints_rad.data(), static_cast<Eigen::Index>(arm_config.park_joints_rad.size()));
      if (absl::Status status = arm.robot->ValidateJointPositions(arm.park_joints); !status.ok()) {
        return absl::InvalidArgumentError(
            absl::StrCat("arms['", arm.name, "'].park_joints_deg: ", status.message()));
      }
    }
    model->arms_.push_back(std::move(arm));
  }
  return model;
}

absl::StatusOr<const CellArm*> CellModel::FindArm(absl::string_view arm_name) const {
  for (const CellArm& arm : arms_) {
    if (arm.name == arm_name) return &arm;
  }
  return absl::NotFoundError(absl::StrCat("arm '", arm_name, "' is not part of cell '", config_.name, "'"));
}

int CellModel::total_dof() const {
  int total = 0;
  for (const CellArm& arm : arms_) total += arm.robot->dof();
  return total;
}

std::vector<robot::BoxObstacle> CellModel::StaticObstacles() const {
  std::vector<robot::BoxObstacle> boxes;
  boxes.push_back(ToObstacle(config_.table));
  for (const BoxConfig& box : config_.obstacles) boxes.push_back(ToObstacle(box));
  return boxes;
}

absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> CellModel::MakeCollisionChecker(
    const std::vector<robot::BoxObstacle>& extra_boxes, const std::map<std::string, robot::HeldObject>& held_objects,
    const robot::CollisionCheckerOptions& options) const {
  for (const auto& [arm_name, held] : held_objects) {
    if (!FindArm(arm_name).ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat("held_objects: arm '", arm_name, "' is not part of cell '", config_.name, "'"));
    }
  }
  std::vector<robot::ArmPlacement> placements;
  for (const CellArm& arm : arms_) {
    robot::ArmPlacement placement;
    placement.name = arm.name;
    placement.model = arm.collision;
    placement.base_in_world = arm.base_in_world;
    if (auto it = held_objects.find(arm.name); it != held_objects.end()) {
      placement.held_object = it->second;
      if (arm.end_effector.is_parallel_gripper()) {
        placement.held_object->max_tool_tilt_rad = arm.end_effector.gripper.max_carry_tilt_rad;
      }
    }
    placements.push_back(std::move(placement));
  }
  std::vector<robot::BoxObstacle> boxes = StaticObstacles();
  boxes.insert(boxes.end(), extra_boxes.begin(), extra_boxes.end());
  return robot::CellCollisionChecker::Create(std::move(placements), std::move(boxes), options);
}

robot::CollisionCheckerOptions CellModel::WithSafetyEnvelope(robot::CollisionCheckerOptions options) const {
  const EnvelopeBox box = SafetyEnvelopeBox(config_);
  options.tool_envelope = Eigen::AlignedBox3d(box.min_m, box.max_m);
  return options;
}

}  // namespace exs2d::cell
