#include "sim/tasks/oracle.h"

#include <Eigen/Geometry>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "common/status/status_macros.h"

namespace exs2d::sim::tasks {
namespace {

double WrapAngle(double angle) { return std::atan2(std::sin(angle), std::cos(angle)); }

// The member of {target + k * period} nearest to current.
double NearestEquivalentYaw(double target, double current, double period) {
  if (period <= 0.0) return current;
  if (period >= 2.0 * M_PI - 1e-9) return WrapAngle(target);
  const double k = std::round((current - target) / period);
  return WrapAngle(target + k * period);
}

ObjectPose3 CurrentPose(const TaskObject& object, const ObjectPoseMap& poses) {
  auto it = poses.find(object.id);
  return it != poses.end() ? it->second : PoseFromSe2(object.pose, object.z_m);
}

// A cloth fold: the grasped corner node's top, laid one node diameter above the top of the corner it goes
// onto, both where they are now; the tool keeps its yaw. The object place pose is the target's bookkeeping
// pose (the cloth moved rigidly by the corner's displacement, as planned from the initial scene).
absl::StatusOr<OracleAction> FoldActionFor(const TaskObject& cloth, const PlaceTarget& target,
                                           const ObjectPoseMap& poses, OracleAction action) {
  ASSIGN_OR_RETURN(const Eigen::Vector3d corner, ClothCornerPosition(cloth, target.fold_corner, poses));
  ASSIGN_OR_RETURN(const Eigen::Vector3d onto, ClothCornerPosition(cloth, target.fold_onto_corner, poses));
  const double r = cloth.cloth_node_radius_m;
  action.pick_position_m = corner + Eigen::Vector3d(0.0, 0.0, r);
  action.place_position_m = onto + Eigen::Vector3d(0.0, 0.0, 3.0 * r);
  action.place_yaw_rad = action.pick_yaw_rad;
  action.object_place_pose = target.pose;
  action.object_place_pose.yaw_rad = action.pick_yaw_rad;
  action.object_place_z_m = target.z_m;
  return action;
}

absl::StatusOr<OracleAction> ActionFor(const Episode& episode, const PlaceTarget& target,
                                       const ObjectPoseMap& poses, bool use_stack_support) {
  const TaskObject* object = FindObject(episode, target.object_id);
  if (object == nullptr) {
    return absl::InvalidArgumentError(absl::StrCat("target of subtask ", target.subtask_id,
                                                   " names unknown object \"", target.object_id, "\""));
  }
  const ObjectPose3 pose = CurrentPose(*object, poses);
  const double current_yaw = YawOf(pose.orientation);
  const Eigen::Vector2d grasp = target.has_grasp_point ? target.grasp_point_m : object->grasp_point_m;
  const Eigen::Vector3d grasp_local(grasp.x(), grasp.y(), object->height_m);

  OracleAction action;
  action.subtask_id = target.subtask_id;
  action.object_id = target.object_id;
  action.target_object_id = target.target_object_id;
  action.pick_position_m = pose.position_m + pose.orientation.normalized() * grasp_local;
  action.pick_yaw_rad = current_yaw;

  if (target.fold_corner >= 0) return FoldActionFor(*object, target, poses, std::move(action));

  domain::Se2Pose place = target.pose;
  double place_z = target.z_m;
  if (use_stack_support && !target.stack_on_object_id.empty()) {
    const TaskObject* support = FindObject(episode, target.stack_on_object_id);
    if (support == nullptr) {
      return absl::InvalidArgumentError(absl::StrCat("target of subtask ", target.subtask_id,
                                                     " stacks on unknown object \"",
                                                     target.stack_on_object_id, "\""));
    }
    const ObjectPose3 support_pose = CurrentPose(*support, poses);
    place.x_m = support_pose.position_m.x();
    place.y_m = support_pose.position_m.y();
    place.yaw_rad = YawOf(support_pose.orientation);
    place_z = support_pose.position_m.z() + support->height_m;
  }
  place.yaw_rad = target.yaw_free
                      ? current_yaw
                      : NearestEquivalentYaw(place.yaw_rad, current_yaw, object->yaw_symmetry_rad);
  action.object_place_pose = place;
  action.object_place_z_m = place_z;
  action.place_yaw_rad = place.yaw_rad;
  action.place_position_m = Eigen::Vector3d(place.x_m, place.y_m, place_z) +
                            Eigen::AngleAxisd(place.yaw_rad, Eigen::Vector3d::UnitZ()) * grasp_local;
  return action;
}

absl::Status CheckTargets(const Episode& episode) {
  if (episode.targets.size() != episode.subtasks.size()) {
    return absl::InvalidArgumentError(absl::StrCat("episode has ", episode.subtasks.size(), " subtasks but ",
                                                   episode.targets.size(), " place targets"));
  }
  for (size_t i = 0; i < episode.subtasks.size(); ++i) {
    if (episode.targets[i].subtask_id != episode.subtasks[i].id) {
      return absl::InvalidArgumentError(absl::StrCat("episode.targets[", i, "] belongs to subtask \"",
                                                     episode.targets[i].subtask_id, "\", expected \"",
                                                     episode.subtasks[i].id, "\""));
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::vector<OracleAction>> OracleActions(const Episode& episode) {
  RETURN_IF_ERROR(CheckTargets(episode));
  const ObjectPoseMap initial = InitialPoses(episode);
  std::vector<OracleAction> actions;
  for (const PlaceTarget& target : episode.targets) {
    ASSIGN_OR_RETURN(OracleAction action, ActionFor(episode, target, initial, /*use_stack_support=*/false));
    actions.push_back(std::move(action));
  }
  return actions;
}

absl::StatusOr<OracleAction> OracleActionFor(const Episode& episode, absl::string_view subtask_id,
                                             const ObjectPoseMap& current_poses) {
  RETURN_IF_ERROR(CheckTargets(episode));
  for (const PlaceTarget& target : episode.targets) {
    if (target.subtask_id == subtask_id) return ActionFor(episode, target, current_poses, true);
  }
  return absl::InvalidArgumentError(absl::StrCat("subtask_id \"", subtask_id, "\" is not in the episode"));
}

}  // namespace exs2d::sim::tasks
