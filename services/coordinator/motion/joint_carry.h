// One object carried by both arms as one rigid body (a tray lifted by both handles): the two members of a
// simultaneity group that pick the same scene object. PlanRound makes their places one rigid move of the
// object (MakePlacesRigid) before anything is solved, and runs their transport as one Cartesian motion in
// which the second tool keeps its pose relative to the first (RigidCarryPath), instead of the free 12-D move
// that other groups take: a free move would stretch or twist the object between the tools.
//
// The move of the object: a turn about world z by theta and a translation, taken from the two grasp points
// and the two grounded release points (the angle between the segment joining them before and after, the
// midpoint onto the midpoint), with the height change the mean of the two. Each tool's release is its grasp
// under that move, and its release yaw its grasp yaw + theta, so the relative tool transform at the release
// equals the one at the grasp exactly.
//
// The carry: the object's reference point (the midpoint of the two tool tips) goes up to the higher of its
// two ends, then level (turning by theta on the way), then down; the tools follow that rigid motion every
// step_m of tool travel (the farther tool's), each step solved by IK seeded with the previous one (both
// arms the same number of steps, so they run side by side on one clock).
//
// A fold (FoldsOntoItself: both members lay the object onto itself, a cloth's near corners onto its far
// ones) is not a rigid object: the part between the grasps and the fold line stays on the table, and a cloth
// does not stretch. Its tools rise only RoundPlannerOptions::fold_lift_m at the grasp (a cup 10 cm straight
// above the near edge of a 0.22 m cloth drags the whole cloth 3.9 cm toward the arms) and the carry is one
// arc (RigidCarryOptions::arc_height_m): the reference point on the straight line between its ends, raised by
// arc_height_m * sin(pi s) (s = 0..1), the corners swung up, over the fold line and down, as the sim's
// two-arm oracle does (services/arm_gateway/backends/sim/README.md, "Cloth").
//
// Frames and units: world frame, meters, radians; tool poses point down (tool z = world -z).
// Thread-safety: pure functions over immutable models.
// Status codes: MakePlacesRigid: INVALID_ARGUMENT when the two grasp points are less than 1 cm apart in xy
// (no direction to turn by). RigidCarryPath: INVALID_ARGUMENT for joints of the wrong size or bad options;
// NOT_FOUND naming the arm and the pose when a step has no IK solution near the previous one, and then
// `*failed_arm` (when given) says which: 0 for arm_a, 1 for arm_b (-1 for any other failure).
#ifndef EXS2D_SERVICES_COORDINATOR_MOTION_JOINT_CARRY_H_
#define EXS2D_SERVICES_COORDINATOR_MOTION_JOINT_CARRY_H_

#include <array>
#include <vector>

#include "Eigen/Core"
#include "Eigen/Geometry"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/cell/cell_model.h"
#include "services/coordinator/motion/round_planner.h"

namespace exs2d::coordinator {

// True when both actions pick one object: the same non-empty pick_object_id.
bool PicksSameObject(const PickPlaceAction& a, const PickPlaceAction& b);

// True when the action lays the object it picks onto itself (place_target_id is its non-empty
// pick_object_id): a fold of a deformable object, which no rigid object allows.
bool FoldsOntoItself(const PickPlaceAction& action);

// Sets both actions' place positions and yaws to one rigid move of the object (the header's rule).
// Idempotent: places that already are one rigid move are kept (to rounding).
absl::Status MakePlacesRigid(PickPlaceAction& a, PickPlaceAction& b);

struct RigidCarryOptions {
  double step_m = 0.005;             // Largest tool travel between two IK solutions.
  double max_joint_step_rad = 0.15;  // Continuity: largest joint change between two steps.
  // 0: up to the higher end, level, down. > 0: one arc, the reference point raised by
  // arc_height_m * sin(pi s) above the straight line between its ends (a fold, the header's rule).
  double arc_height_m = 0.0;
};

// The joint paths of arm_a (from q_a) and arm_b (from q_b), both starting at their configurations (included)
// and with the same number of waypoints, carrying the object so that arm_a's tool ends at `tool_a_goal` and
// arm_b's tool at the same rigid move of its start pose.
absl::StatusOr<std::array<std::vector<Eigen::VectorXd>, 2>> RigidCarryPath(
    const cell::CellArm& arm_a, const Eigen::VectorXd& q_a, const cell::CellArm& arm_b,
    const Eigen::VectorXd& q_b, const Eigen::Isometry3d& tool_a_goal, const RigidCarryOptions& options = {},
    int* failed_arm = nullptr);

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_MOTION_JOINT_CARRY_H_
