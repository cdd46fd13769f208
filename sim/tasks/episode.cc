#include "sim/tasks/episode.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"

namespace exs2d::sim::tasks {

absl::string_view SplitName(Split split) {
  switch (split) {
    case Split::kTrain:
      return "train";
    case Split::kEval:
      return "eval";
  }
  return "train";
}

absl::StatusOr<Split> ParseSplit(absl::string_view name) {
  if (name == "train") return Split::kTrain;
  if (name == "eval" || name == "test" || name == "val") return Split::kEval;
  return absl::InvalidArgumentError(
      absl::StrCat("split: unknown split \"", name, "\"; expected train or eval"));
}

absl::Status ValidateWorkspace(const Workspace& workspace) {
  const std::pair<const char*, double> bounds[] = {{"workspace.x_min_m", workspace.x_min_m},
                                                   {"workspace.x_max_m", workspace.x_max_m},
                                                   {"workspace.y_min_m", workspace.y_min_m},
                                                   {"workspace.y_max_m", workspace.y_max_m}};
  for (const auto& [field, value] : bounds) {
    if (!std::isfinite(value)) return absl::InvalidArgumentError(absl::StrCat(field, " is not finite"));
  }
  if (workspace.x_max_m <= workspace.x_min_m) {
    return absl::InvalidArgumentError(absl::StrCat("workspace.x_max_m (", workspace.x_max_m,
                                                   ") must exceed workspace.x_min_m (", workspace.x_min_m,
                                                   ")"));
  }
  if (workspace.y_max_m <= workspace.y_min_m) {
    return absl::InvalidArgumentError(absl::StrCat("workspace.y_max_m (", workspace.y_max_m,
                                                   ") must exceed workspace.y_min_m (", workspace.y_min_m,
                                                   ")"));
  }
  return absl::OkStatus();
}

absl::string_view GoalMetricName(GoalMetric metric) {
  switch (metric) {
    case GoalMetric::kStack:
      return "stack";
    case GoalMetric::kPose:
      return "pose";
    case GoalMetric::kZone:
      return "zone";
    case GoalMetric::kCover:
      return "cover";
    case GoalMetric::kCarry:
      return "carry";
    case GoalMetric::kFold:
      return "fold";
  }
  return "pose";
}

Eigen::Vector3d ClothCornerOffset(const TaskObject& cloth, int corner) {
  const double h = 0.5 * (cloth.cloth_count - 1) * cloth.cloth_spacing_m;
  return Eigen::Vector3d(corner >= 2 ? h : -h, corner % 2 == 1 ? h : -h, cloth.cloth_node_radius_m);
}

std::string ClothCornerId(absl::string_view cloth_id, int corner) {
  return absl::StrCat(cloth_id, "#corner", corner);
}

absl::StatusOr<Eigen::Vector3d> ClothCornerPosition(const TaskObject& cloth, int corner,
                                                    const ObjectPoseMap& poses) {
  if (cloth.cloth_count <= 0) {
    return absl::InvalidArgumentError(absl::StrCat("object \"", cloth.id, "\" is not a cloth"));
  }
  if (corner < 0 || corner >= kClothCorners) {
    return absl::InvalidArgumentError(absl::StrCat("corner: ", corner, " is not a cloth corner (0..3)"));
  }
  auto node = poses.find(ClothCornerId(cloth.id, corner));
  if (node != poses.end()) return node->second.position_m;
  auto it = poses.find(cloth.id);
  const ObjectPose3 pose = it != poses.end() ? it->second : PoseFromSe2(cloth.pose, cloth.z_m);
  return pose.position_m + pose.orientation.normalized() * ClothCornerOffset(cloth, corner);
}

const TaskObject* FindObject(const Episode& episode, absl::string_view id) {
  for (const TaskObject& object : episode.objects) {
    if (object.id == id) return &object;
  }
  return nullptr;
}

ObjectPose3 PoseFromSe2(const domain::Se2Pose& pose, double z_m) {
  ObjectPose3 result;
  result.position_m = Eigen::Vector3d(pose.x_m, pose.y_m, z_m);
  result.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(pose.yaw_rad, Eigen::Vector3d::UnitZ()));
  return result;
}

ObjectPoseMap InitialPoses(const Episode& episode) {
  ObjectPoseMap poses;
  for (const TaskObject& object : episode.objects) poses[object.id] = PoseFromSe2(object.pose, object.z_m);
  return poses;
}

double YawOf(const Eigen::Quaterniond& orientation) {
  const Eigen::Vector3d x_axis = orientation.normalized() * Eigen::Vector3d::UnitX();
  return std::atan2(x_axis.y(), x_axis.x());
}

}  // namespace exs2d::sim::tasks
