#include "services/coordinator/motion/joint_carry.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "services/coordinator/motion/cartesian_path.h"

namespace exs2d::coordinator {
namespace {

constexpr double kMinGraspSpacingM = 0.01;

double WrapAngle(double angle) { return std::atan2(std::sin(angle), std::cos(angle)); }

// One leg of the carry: the reference point from `from` to `to`, raised by arc_height_m * sin(pi s) on the
// way, while the turn goes from `turn_from` to `turn_to` (fractions of the whole rotation).
struct Leg {
  Eigen::Vector3d from;
  Eigen::Vector3d to;
  double turn_from = 0.0;
  double turn_to = 0.0;
  double arc_height_m = 0.0;

  Eigen::Vector3d At(double s) const {
    return from + s * (to - from) + Eigen::Vector3d(0.0, 0.0, arc_height_m * std::sin(M_PI * s));
  }
  // An upper bound of the reference point's path length (the chord plus the arc's rise and fall).
  double Length() const { return (to - from).norm() + 2.0 * arc_height_m; }
};

// The legs of the reference point from `centre` to `centre_goal`: one arc for a fold, else up to the higher
// end, level (turning), down.
std::vector<Leg> CarryLegs(const Eigen::Vector3d& centre, const Eigen::Vector3d& centre_goal,
                           double arc_height_m) {
  if (arc_height_m > 0.0) return {Leg{centre, centre_goal, 0.0, 1.0, arc_height_m}};
  const double top = std::max(centre.z(), centre_goal.z());
  const Eigen::Vector3d up(centre.x(), centre.y(), top);
  const Eigen::Vector3d over(centre_goal.x(), centre_goal.y(), top);
  return {Leg{centre, up, 0.0, 0.0}, Leg{up, over, 0.0, 1.0}, Leg{over, centre_goal, 1.0, 1.0}};
}

}  // namespace

bool PicksSameObject(const PickPlaceAction& a, const PickPlaceAction& b) {
  return !a.pick_object_id.empty() && a.pick_object_id == b.pick_object_id;
}

bool FoldsOntoItself(const PickPlaceAction& action) {
  return !action.pick_object_id.empty() && action.place_target_id == action.pick_object_id;
}

absl::Status MakePlacesRigid(PickPlaceAction& a, PickPlaceAction& b) {
  const Eigen::Vector2d pick_span = (b.pick_position_m - a.pick_position_m).head<2>();
  if (pick_span.norm() < kMinGraspSpacingM) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "actions[%s, %s].pick_position_m: the two grasps of %s are %.4f m apart (at least %.2f m needed "
        "to carry it with both arms)",
        a.subtask_id, b.subtask_id, a.pick_object_id, pick_span.norm(), kMinGraspSpacingM));
  }
  const Eigen::Vector2d place_span = (b.place_position_m - a.place_position_m).head<2>();
  const double theta =
      place_span.norm() < kMinGraspSpacingM
          ? 0.0
          : WrapAngle(std::atan2(place_span.y(), place_span.x()) - std::atan2(pick_span.y(), pick_span.x()));
  const Eigen::Vector2d pick_centre = 0.5 * (a.pick_position_m + b.pick_position_m).head<2>();
  const Eigen::Vector2d place_centre = 0.5 * (a.place_position_m + b.place_position_m).head<2>();
  const double rise = 0.5 * ((a.place_position_m.z() - a.pick_position_m.z()) +
                             (b.place_position_m.z() - b.pick_position_m.z()));
  const Eigen::Rotation2Dd turn(theta);
  for (PickPlaceAction* action : {&a, &b}) {
    const Eigen::Vector2d xy = place_centre + turn * (action->pick_position_m.head<2>() - pick_centre);
    action->place_position_m = Eigen::Vector3d(xy.x(), xy.y(), action->pick_position_m.z() + rise);
    action->place_yaw_rad = WrapAngle(action->pick_yaw_rad + theta);
  }
  return absl::OkStatus();
}

absl::StatusOr<std::array<std::vector<Eigen::VectorXd>, 2>> RigidCarryPath(
    const cell::CellArm& arm_a, const Eigen::VectorXd& q_a, const cell::CellArm& arm_b,
    const Eigen::VectorXd& q_b, const Eigen::Isometry3d& tool_a_goal, const RigidCarryOptions& options,
    int* failed_arm) {
  if (failed_arm != nullptr) *failed_arm = -1;
  if (q_a.size() != arm_a.robot->dof() || !q_a.allFinite() || q_b.size() != arm_b.robot->dof() ||
      !q_b.allFinite()) {
    return absl::InvalidArgumentError(
        absl::StrCat("q_a, q_b: expected the finite joints of arms ", arm_a.name, " and ", arm_b.name));
  }
  if (!(options.step_m > 0.0) || !(options.max_joint_step_rad > 0.0) || !(options.arc_height_m >= 0.0)) {
    return absl::InvalidArgumentError(
        "options: step_m and max_joint_step_rad must be > 0, arc_height_m >= 0");
  }
  const std::array<const cell::CellArm*, 2> arms = {&arm_a, &arm_b};
  const std::array<Eigen::Isometry3d, 2> start = {arm_a.ToolPoseInWorld(q_a), arm_b.ToolPoseInWorld(q_b)};
  // The object's move, as the first tool's.
  const Eigen::Isometry3d move = tool_a_goal * start[0].inverse();
  const Eigen::Quaterniond rotation(move.linear());
  const Eigen::Vector3d centre = 0.5 * (start[0].translation() + start[1].translation());
  const std::vector<Leg> legs = CarryLegs(centre, move * centre, options.arc_height_m);
  double radius = 0.0;
  for (const Eigen::Isometry3d& tool : start) radius = std::max(radius, (tool.translation() - centre).norm());
  const double angle = Eigen::AngleAxisd(rotation).angle();

  std::array<std::vector<Eigen::VectorXd>, 2> paths = {std::vector<Eigen::VectorXd>{q_a},
                                                       std::vector<Eigen::VectorXd>{q_b}};
  Eigen::VectorXd solution;
  for (const Leg& leg : legs) {
    const double travel = leg.Length() + (leg.turn_to - leg.turn_from) * angle * radius;
    const int steps = static_cast<int>(std::ceil(travel / options.step_m - 1e-9));
    for (int i = 1; i <= steps; ++i) {
      const double s = static_cast<double>(i) / steps;
      const double turn = leg.turn_from + s * (leg.turn_to - leg.turn_from);
      Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
      motion.linear() = Eigen::Quaterniond::Identity().slerp(turn, rotation).toRotationMatrix();
      motion.translation() = leg.At(s) - motion.linear() * centre;
      for (int k = 0; k < 2; ++k) {
        const Eigen::Isometry3d pose = motion * start[k];
        const bool solved =
            arms[k]->ik->SolveFromSeed(arms[k]->base_in_world.inverse() * pose, paths[k].back(), &solution);
        if (failed_arm != nullptr &&
            !(solved && (solution - paths[k].back()).cwiseAbs().maxCoeff() <= options.max_joint_step_rad)) {
          *failed_arm = k;
        }
        if (!solved) {
          return absl::NotFoundError(
              absl::StrCat("no IK solution on the joint carry for ", DescribePose(arms[k]->name, pose)));
        }
        if ((solution - paths[k].back()).cwiseAbs().maxCoeff() > options.max_joint_step_rad) {
          return absl::NotFoundError(absl::StrCat("the joint carry is not continuous in joint space at ",
                                                  DescribePose(arms[k]->name, pose)));
        }
        paths[k].push_back(solution);
      }
    }
  }
  return paths;
}

}  // namespace exs2d::coordinator
