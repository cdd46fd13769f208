// The kinematic and collision model of a whole cell, built from a CellConfig: for each arm its RobotModel
// (URDF), InverseKinematics and ArmCollisionModel, placed at its base pose; plus the static boxes (table and
// obstacles). Coordinator and arm gateway both start from this.
//
// Frames and units: world frame, meters, radians. Arm joint vectors in each arm's joint order.
//
// Thread-safety: immutable after Create; all methods const and safe to call concurrently.
//
// Status codes: Create forwards the URDF loader's codes (NOT_FOUND for a missing URDF file, INVALID_ARGUMENT
// for a bad one, prefixed with the arm name) and returns INVALID_ARGUMENT for a park pose of the wrong size
// or outside the joint limits. FindArm returns NOT_FOUND for an unknown arm name. The world-frame IK helper
// returns what InverseKinematics::Solve returns. MakeCollisionChecker returns INVALID_ARGUMENT for a held
// object on an unknown arm or a bad box.
#ifndef EXS2D_COMMON_CELL_CELL_MODEL_H_
#define EXS2D_COMMON_CELL_CELL_MODEL_H_

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "Eigen/Geometry"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/cell/cell_config.h"
#include "common/domain/scene.h"
#include "common/robot/arm_collision_model.h"
#include "common/robot/cell_collision_checker.h"
#include "common/robot/collision_types.h"
#include "common/robot/inverse_kinematics.h"
#include "common/robot/robot_model.h"

namespace exs2d::cell {

struct CellArm {
  std::string name;
  Eigen::Isometry3d base_in_world = Eigen::Isometry3d::Identity();
  Eigen::VectorXd park_joints;  // The park pose from the config; the midpoint of the limits when not given.
  std::shared_ptr<const robot::RobotModel> robot;
  std::shared_ptr<const robot::InverseKinematics> ik;
  // The URDF's geometry and, with a parallel gripper, its two fingers open (FingerBoxes).
  std::shared_ptr<const robot::ArmCollisionModel> collision;
  EndEffectorConfig end_effector;  // From the config.

  // Tool frame pose in the world frame.
  Eigen::Isometry3d ToolPoseInWorld(const Eigen::Ref<const Eigen::VectorXd>& q) const;
  // IK for a world-frame tool pose (see InverseKinematics::Solve).
  absl::StatusOr<Eigen::VectorXd> SolveIkInWorld(const Eigen::Isometry3d& tool_in_world,
                                                 const Eigen::VectorXd& primary_seed,
                                                 const std::vector<Eigen::VectorXd>& extra_seeds = {},
                                                 const robot::IkAcceptFn& accept = nullptr) const;
};

// A parallel gripper's two fingers, fully open, as collision boxes in the tool frame ("finger_neg_x",
// "finger_pos_x"): each finger_thickness_m along the closing direction (x) outside the stroke, finger_width_m
// across (y), finger_length_m back from the tips along -z. Open is the widest the fingers are while the arm
// moves without an object (and the whole descent); closed on an object they lie inside these boxes.
std::vector<robot::ArmCollisionOptions::ToolBox> FingerBoxes(const ParallelGripperConfig& gripper);

struct CellModelOptions {
  robot::IkOptions ik;
  robot::ArmCollisionOptions collision;
};

class CellModel final {
 public:
  static absl::StatusOr<std::unique_ptr<CellModel>> Create(const CellConfig& config,
                                                          const CellModelOptions& options = {});

  const CellConfig& config() const { return config_; }
  // In config order.
  const std::vector<CellArm>& arms() const { return arms_; }
  absl::StatusOr<const CellArm*> FindArm(absl::string_view arm_name) const;
  // Sum of the arms' dof (12 for the dual-arm cell).
  int total_dof() const;

  // Table and configured obstacles as collision boxes.
  std::vector<robot::BoxObstacle> StaticObstacles() const;

  // Checker over all arms (config order: state = concatenated joints), the static obstacles plus
  // `extra_boxes` (e.g. scene objects), and held objects keyed by arm name. A parallel-gripper arm that
  // holds one keeps its tool within the gripper's max_carry_tilt_rad of pointing down
  // ("left/held:<name> / carry_tilt_limit" beyond it), for the planner and the gateway's safety layer alike.
  absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> MakeCollisionChecker(
      const std::vector<robot::BoxObstacle>& extra_boxes = {},
      const std::map<std::string, robot::HeldObject>& held_objects = {},
      const robot::CollisionCheckerOptions& options = {}) const;

  // `options` with tool_envelope set to the cell's safety envelope (common/cell/safety_envelope.h): a
  // checker built with it treats every state whose tool tip (any arm) leaves the envelope as in collision
  // ("left/tool_tip / safety_envelope"). The coordinator plans with it; the gateway refuses such waypoints.
  robot::CollisionCheckerOptions WithSafetyEnvelope(robot::CollisionCheckerOptions options = {}) const;

 private:
  CellModel() = default;

  CellConfig config_;
  std::vector<CellArm> arms_;
};

}  // namespace exs2d::cell

#endif  // EXS2D_COMMON_CELL_CELL_MODEL_H_
