#include "services/coordinator/motion/action_kinematics.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "absl/strings/str_cat.h"
#include "common/robot/pose_utils.h"
#include "services/coordinator/motion/cartesian_path.h"
#include "services/coordinator/motion/joint_carry.h"
#include "services/coordinator/motion/motion_failure.h"

namespace exs2d::coordinator {
namespace {

// The first state of `path` that `accept` rejects; null when it accepts every one.
const Eigen::VectorXd* FirstRejected(const std::vector<Eigen::VectorXd>& path,
                                     const robot::IkAcceptFn& accept) {
  for (const Eigen::VectorXd& q : path) {
    if (!accept(q)) return &q;
  }
  return nullptr;
}

// Straight descent from the hover solution, every state accepted; if that branch cannot reach the target
// continuously (a joint limit or a singularity on the way) or sweeps through something, solve the target
// itself on a branch whose straight rise to the hover is accepted all the way (IK's random restarts reach
// the other elbow and wrist branches) and use that rise reversed.
absl::StatusOr<std::vector<Eigen::VectorXd>> Descent(
    const cell::CellArm& arm, const Eigen::VectorXd& q_hover, const Eigen::Isometry3d& hover,
    const Eigen::Isometry3d& target, const robot::IkAcceptFn& accept, const WhyNotFn& why_not,
    const ContactFn& contact_of, const RoundPlannerOptions& options,
    std::optional<std::pair<std::string, std::string>>* contact) {
  absl::StatusOr<std::vector<Eigen::VectorXd>> down =
      StraightLinePath(arm, q_hover, target, options.cartesian);
  const Eigen::VectorXd* blocked = down.ok() ? FirstRejected(*down, accept) : nullptr;
  if (down.ok() && blocked == nullptr) return down;
  *contact = blocked != nullptr ? contact_of(*blocked) : std::nullopt;
  auto rise_accepted = [&](const Eigen::VectorXd& q) {
    if (!accept(q)) return false;
    absl::StatusOr<std::vector<Eigen::VectorXd>> rise = StraightLinePath(arm, q, hover, options.cartesian);
    return rise.ok() && FirstRejected(*rise, accept) == nullptr;
  };
  absl::StatusOr<Eigen::VectorXd> q_target =
      arm.SolveIkInWorld(target, q_hover, {arm.park_joints}, rise_accepted);
  if (!q_target.ok()) {
    return down.ok() ? absl::NotFoundError(absl::StrCat(
                           "no collision-free straight descent to ", DescribePose(arm.name, target),
                           " on any IK branch (straight down: ", why_not(*blocked), ")"))
                     : down.status();
  }
  absl::StatusOr<std::vector<Eigen::VectorXd>> up =
      StraightLinePath(arm, *q_target, hover, options.cartesian);
  if (!up.ok()) return up.status();
  std::reverse(up->begin(), up->end());
  return up;
}

absl::StatusOr<ArmKinematics> SolveActionAtYaw(const cell::CellArm& arm, const PickPlaceAction& action,
                                               const Eigen::VectorXd& seed, const ArmFilters& filters,
                                               const RoundPlannerOptions& options) {
  // The typed failure of this arm for this action in `phase`: against what the descent's blocked state
  // touches, else unreachable (no IK, no continuous straight segment).
  auto failed = [&](absl::Status status, ActionPhase phase,
                    const std::optional<std::pair<std::string, std::string>>& contact) {
    MotionFailure failure;
    if (contact.has_value() && filters.names != nullptr) {
      failure = FailureFromContact(contact->first, contact->second, filters.names->arms, {arm.name},
                                   filters.names->scene);
    } else {
      failure.against = Obstruction::kUnreachable;
    }
    failure.subtask_id = action.subtask_id;
    failure.arm = arm.name;
    failure.phase = phase;
    return WithMotionFailure(std::move(status), failure);
  };
  std::optional<std::pair<std::string, std::string>> contact;
  // A fold's corner stays low: the cloth between the cup and the fold line does not stretch (joint_carry.h).
  const Eigen::Vector3d up(0, 0, FoldsOntoItself(action) ? options.fold_lift_m : options.approach_height_m);
  const Eigen::Isometry3d prepick = robot::TopDownToolPose(action.pick_position_m + up, action.pick_yaw_rad);
  const Eigen::Isometry3d pick = robot::TopDownToolPose(action.pick_position_m, action.pick_yaw_rad);
  const Eigen::Isometry3d preplace =
      robot::TopDownToolPose(action.place_position_m + up, action.place_yaw_rad);
  const Eigen::Isometry3d place = robot::TopDownToolPose(action.place_position_m, action.place_yaw_rad);
  ArmKinematics kinematics;
  absl::StatusOr<Eigen::VectorXd> q =
      arm.SolveIkInWorld(prepick, seed, {arm.park_joints}, filters.pick_accept);
  if (!q.ok()) {
    return failed(
        absl::NotFoundError(absl::StrCat("subtask ", action.subtask_id, ": arm cannot reach pre-pick pose ",
                                         DescribePose(arm.name, prepick))),
        ActionPhase::kPickHover, std::nullopt);
  }
  absl::StatusOr<std::vector<Eigen::VectorXd>> descent =
      Descent(arm, *q, prepick, pick, filters.pick_accept, filters.pick_why_not, filters.pick_contact,
              options, &contact);
  if (!descent.ok()) {
    return failed(absl::NotFoundError(absl::StrCat("subtask ", action.subtask_id,
                                                   ": pick descent: ", descent.status().message())),
                  ActionPhase::kPickDescent, contact);
  }
  kinematics.pick_descent = *std::move(descent);
  kinematics.q_prepick = kinematics.pick_descent.front();
  // A parallel gripper carries upright (max_carry_tilt_rad, a collision to the planners beyond it): the
  // pre-place solution must be one the carrying tool can reach without tipping, so its straight joint path
  // from the pre-pick stays within the limit. Otherwise it may lie on the other wrist branch (joint 5 at +90
  // degrees instead of -90, both top-down), which only a path through a horizontal tool joins.
  // Clear of the scene boxes but the held object and the target, where the filters have that check.
  const robot::IkAcceptFn& place_side = filters.place_accept ? filters.place_accept : filters.accept;
  const WhyNotFn& place_why_not = filters.place_accept ? filters.place_why_not : filters.why_not;
  const ContactFn& place_contact = filters.place_accept ? filters.place_contact : filters.contact;
  robot::IkAcceptFn place_accept = place_side;
  if (arm.end_effector.is_parallel_gripper()) {
    const double min_down_cos = std::cos(arm.end_effector.gripper.max_carry_tilt_rad);
    const Eigen::VectorXd from = kinematics.q_prepick;
    place_accept = [&arm, accept = place_side, from, min_down_cos](const Eigen::VectorXd& candidate) {
      if (accept && !accept(candidate)) return false;
      constexpr int kSamples = 16;
      for (int i = 1; i <= kSamples; ++i) {
        const Eigen::VectorXd between = from + (candidate - from) * (static_cast<double>(i) / kSamples);
        if (!(robot::ToolDownCosine(arm.ToolPoseInWorld(between).rotation()) >= min_down_cos)) return false;
      }
      return true;
    };
  }
  q = arm.SolveIkInWorld(preplace, kinematics.q_prepick, {seed, arm.park_joints}, place_accept);
  if (!q.ok()) {
    return failed(
        absl::NotFoundError(absl::StrCat("subtask ", action.subtask_id, ": arm cannot reach pre-place pose ",
                                         DescribePose(arm.name, preplace))),
        ActionPhase::kPlaceHover, std::nullopt);
  }
  // The same for the place descent: its fallback solves the release on another branch and rises from it.
  descent = Descent(arm, *q, preplace, place, place_accept, place_why_not, place_contact, options, &contact);
  if (!descent.ok()) {
    return failed(absl::NotFoundError(absl::StrCat("subtask ", action.subtask_id,
                                                   ": place descent: ", descent.status().message())),
                  ActionPhase::kPlaceDescent, contact);
  }
  kinematics.place_descent = *std::move(descent);
  kinematics.q_preplace = kinematics.place_descent.front();
  return kinematics;
}

}  // namespace

BodyNames NamesOf(const cell::CellModel& cell, const std::vector<robot::BoxObstacle>& scene_boxes) {
  BodyNames names;
  for (const cell::CellArm& arm : cell.arms()) names.arms.push_back(arm.name);
  for (const robot::BoxObstacle& box : scene_boxes) names.scene.insert(box.name);
  return names;
}

absl::StatusOr<ArmKinematics> SolveAction(const cell::CellArm& arm, const PickPlaceAction& action,
                                          const Eigen::VectorXd& seed, const ArmFilters& filters,
                                          const RoundPlannerOptions& options) {
  // Suction: quarter turns only. Each failing delta costs a full IK search, and an arm that cannot reach a
  // pose at all (the far side of the table) pays for every one of them (motion benchmark: 8 deltas tripled
  // the PlanRound time; the seed-7 demo tasks need no more than these).
  std::vector<double> deltas = {0.0, M_PI / 2, -M_PI / 2, M_PI};
  PickPlaceAction grasp = action;
  if (arm.end_effector.is_parallel_gripper()) {
    const cell::ParallelGripperConfig& gripper = arm.end_effector.gripper;
    const double narrow_m = std::min(action.held_size_m.x(), action.held_size_m.y());
    if (!(narrow_m < gripper.stroke_m)) {
      MotionFailure failure;
      failure.subtask_id = action.subtask_id;
      failure.arm = arm.name;
      failure.phase = ActionPhase::kGrasp;
      failure.against = Obstruction::kUnreachable;
      return WithMotionFailure(
          absl::NotFoundError(absl::StrCat("subtask ", action.subtask_id, ": the object is ", narrow_m,
                                           " m across its narrow side, wider than arm ", arm.name,
                                           "'s gripper opens (stroke_m ", gripper.stroke_m, ")")),
          failure);
    }
    // The fingers (tool x) close across a side that fits between them, either way round: the narrow side
    // first, then the other if it fits too (a cube: every quarter turn).
    const std::vector<double> across_x = {0.0, M_PI}, across_y = {M_PI / 2, -M_PI / 2};
    const bool x_first = action.held_size_m.x() <= action.held_size_m.y();
    deltas = x_first ? across_x : across_y;
    const double other_m = x_first ? action.held_size_m.y() : action.held_size_m.x();
    if (other_m < gripper.stroke_m) {
      for (double delta : x_first ? across_y : across_x) deltas.push_back(delta);
    }
    // The finger tips go grasp_depth_m below the top face at the grasp and the release; at most half the
    // object's height, so they never reach what it stands on.
    const double depth_m = std::min(gripper.grasp_depth_m, 0.5 * action.held_size_m.z());
    grasp.pick_position_m.z() -= depth_m;
    grasp.place_position_m.z() -= depth_m;
  }
  absl::Status first_error;
  for (double delta : deltas) {
    PickPlaceAction turned = grasp;
    turned.pick_yaw_rad += delta;
    turned.place_yaw_rad += delta;
    absl::StatusOr<ArmKinematics> kinematics = SolveActionAtYaw(arm, turned, seed, filters, options);
    if (kinematics.ok()) {
      const Eigen::Matrix3d in_tool =
          robot::TopDownToolPose(Eigen::Vector3d::Zero(), turned.pick_yaw_rad).rotation().transpose() *
          robot::TopDownToolPose(Eigen::Vector3d::Zero(), action.pick_yaw_rad).rotation();
      kinematics->held_yaw_in_tool_rad = std::atan2(in_tool(1, 0), in_tool(0, 0));
      kinematics->grasp_depth_m = action.pick_position_m.z() - grasp.pick_position_m.z();
      return kinematics;
    }
    if (first_error.ok()) first_error = kinematics.status();
  }
  return first_error;
}

}  // namespace exs2d::coordinator
