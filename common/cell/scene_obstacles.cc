#include "common/cell/scene_obstacles.h"

#include <algorithm>

#include "common/robot/pose_utils.h"

namespace exs2d::cell {
namespace {

// Below this along any axis an object is a marking, not a body (the coordinator's earlier rule for boxes).
constexpr double kMinExtentM = 1e-4;

}  // namespace

bool IsFlatMarking(const domain::SceneObject& object) {
  return object.category == domain::ObjectCategory::kZone ||
         object.category == domain::ObjectCategory::kKitHole || !(object.size_x_m > kMinExtentM) ||
         !(object.size_y_m > kMinExtentM) || !(object.size_z_m > kMinExtentM);
}

std::vector<robot::BoxObstacle> ObstaclesFromScene(const domain::SceneDescription& scene,
                                                   const std::vector<std::string>& exclude_ids) {
  std::vector<robot::BoxObstacle> boxes;
  for (const domain::SceneObject& object : scene.objects) {
    if (IsFlatMarking(object)) continue;
    if (std::find(exclude_ids.begin(), exclude_ids.end(), object.id) != exclude_ids.end()) continue;
    robot::BoxObstacle box;
    box.name = object.id;
    box.pose_in_world = robot::MakePoseXyzYaw(
        Eigen::Vector3d(object.pose.x_m, object.pose.y_m, object.top_height_m - object.size_z_m / 2.0),
        object.pose.yaw_rad);
    box.size_m = Eigen::Vector3d(object.size_x_m, object.size_y_m, object.size_z_m);
    boxes.push_back(std::move(box));
  }
  return boxes;
}

}  // namespace exs2d::cell
