#include "common/cell/scene_obstacles.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "common/robot/pose_utils.h"

namespace exs2d::cell {
namespace {

// Below this along any axis an object is a marking, not a body (the coordinator's earlier rule for boxes).
constexpr double kMinExtentM = 1e-4;

// A box in the object's own frame (centre, yaw about z and full extents), named by the object's id.
robot::BoxObstacle Part(const domain::SceneObject& object, const Eigen::Vector3d& centre_in_object,
                        double yaw_in_object_rad, const Eigen::Vector3d& size_m) {
  const Eigen::Isometry3d object_in_world =
      robot::MakePoseXyzYaw(Eigen::Vector3d(object.pose.x_m, object.pose.y_m, 0.0), object.pose.yaw_rad);
  robot::BoxObstacle box;
  box.name = object.id;
  box.pose_in_world = object_in_world * robot::MakePoseXyzYaw(centre_in_object, yaw_in_object_rad);
  box.size_m = size_m;
  return box;
}

// A measured container's floor and walls (the header's rule), all within its box.
void AppendContainerParts(const domain::SceneObject& object, std::vector<robot::BoxObstacle>& boxes) {
  const domain::ContainerOpening& opening = *object.opening;
  const double hx = 0.5 * object.size_x_m, hy = 0.5 * object.size_y_m;
  const double t = opening.wall_thickness_m;
  const double bottom = object.top_height_m - object.size_z_m;
  const double wall_z = object.top_height_m - 0.5 * object.size_z_m;
  // At a joint of a side wall and a corner wall (45 degrees apart) the inner wedge between their end faces
  // reaches t tan(22.5 deg) along the side past the joint: the side walls run that much further.
  const double overrun = t * std::tan(M_PI / 8.0);
  const bool chamfered = opening.corner_cut_m >= overrun && opening.corner_cut_m > kMinExtentM;
  const double c = chamfered ? opening.corner_cut_m : 0.0;

  if (opening.floor_height_m > kMinExtentM) {
    const double floor_z = bottom + 0.5 * opening.floor_height_m;
    // The inner outline's chamfer: the cut line moved t inwards along its normal.
    const double inner_cut = chamfered ? c - t * (2.0 - std::sqrt(2.0)) : 0.0;
    if (inner_cut > kMinExtentM) {
      boxes.push_back(Part(object, {0.0, 0.0, floor_z}, 0.0,
                           {2.0 * (hx - t), 2.0 * (hy - t - inner_cut), opening.floor_height_m}));
      boxes.push_back(Part(object, {0.0, 0.0, floor_z}, 0.0,
                           {2.0 * (hx - t - inner_cut), 2.0 * (hy - t), opening.floor_height_m}));
    } else {
      boxes.push_back(
          Part(object, {0.0, 0.0, floor_z}, 0.0, {2.0 * (hx - t), 2.0 * (hy - t), opening.floor_height_m}));
    }
  }
  // Side walls: along x at y = +-(hy - t/2), along y at x = +-(hx - t/2).
  const double along_x = chamfered ? 2.0 * (hx - c + overrun) : 2.0 * hx;
  const double along_y = chamfered ? 2.0 * (hy - c + overrun) : 2.0 * (hy - t);
  for (const double side : {-1.0, 1.0}) {
    boxes.push_back(Part(object, {0.0, side * (hy - 0.5 * t), wall_z}, 0.0, {along_x, t, object.size_z_m}));
  }
  for (const double side : {-1.0, 1.0}) {
    boxes.push_back(Part(object, {side * (hx - 0.5 * t), 0.0, wall_z}, 0.0, {t, along_y, object.size_z_m}));
  }
  if (!chamfered) return;
  // Corner walls: outer face on the cut from (sx (hx - c), sy hy) to (sx hx, sy (hy - c)), t thick inwards.
  for (const double sx : {-1.0, 1.0}) {
    for (const double sy : {-1.0, 1.0}) {
      const Eigen::Vector3d normal(sx / std::sqrt(2.0), sy / std::sqrt(2.0), 0.0);
      const Eigen::Vector3d middle(sx * (hx - 0.5 * c), sy * (hy - 0.5 * c), wall_z);
      boxes.push_back(Part(object, middle - 0.5 * t * normal, std::atan2(sy, sx),
                           {t, std::sqrt(2.0) * c, object.size_z_m}));
    }
  }
}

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
    if (object.opening.has_value() && domain::ValidateOpening(object, object.id).ok()) {
      AppendContainerParts(object, boxes);
      continue;
    }
    boxes.push_back(Part(object, {0.0, 0.0, object.top_height_m - object.size_z_m / 2.0}, 0.0,
                         {object.size_x_m, object.size_y_m, object.size_z_m}));
  }
  return boxes;
}

std::optional<robot::BoxObstacle> EnclosingBox(const std::vector<robot::BoxObstacle>& boxes,
                                               const std::string& name) {
  const robot::BoxObstacle* first = nullptr;
  Eigen::Vector3d low = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d high = -low;
  for (const robot::BoxObstacle& box : boxes) {
    if (box.name != name) continue;
    if (first == nullptr) first = &box;
    const Eigen::Isometry3d box_in_first = first->pose_in_world.inverse() * box.pose_in_world;
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d local(((corner & 1) ? 0.5 : -0.5) * box.size_m.x(),
                                  ((corner & 2) ? 0.5 : -0.5) * box.size_m.y(),
                                  ((corner & 4) ? 0.5 : -0.5) * box.size_m.z());
      const Eigen::Vector3d p = box_in_first * local;
      low = low.cwiseMin(p);
      high = high.cwiseMax(p);
    }
  }
  if (first == nullptr) return std::nullopt;
  robot::BoxObstacle enclosing;
  enclosing.name = name;
  enclosing.pose_in_world = first->pose_in_world;
  enclosing.pose_in_world.translation() = first->pose_in_world * (0.5 * (low + high));
  enclosing.size_m = high - low;
  return enclosing;
}

std::set<std::string> RidingOn(const std::vector<robot::BoxObstacle>& boxes,
                               const std::string& carrier_name) {
  std::set<std::string> riders;
  const std::optional<robot::BoxObstacle> carrier = EnclosingBox(boxes, carrier_name);
  if (!carrier.has_value()) return riders;
  // World z extent of a box (any orientation).
  auto z_range = [](const robot::BoxObstacle& box) {
    const double half = (box.pose_in_world.linear().cwiseAbs() * (0.5 * box.size_m)).z();
    const double centre = box.pose_in_world.translation().z();
    return std::make_pair(centre - half, centre + half);
  };
  constexpr double kAboveBottomM = 0.001;
  const auto [carrier_bottom, carrier_top] = z_range(*carrier);
  for (const robot::BoxObstacle& box : boxes) {
    if (box.name == carrier_name || riders.count(box.name) > 0) continue;
    if (!robot::CoversXy(*carrier, box.pose_in_world.translation())) continue;
    const double bottom = z_range(box).first;
    if (bottom > carrier_bottom + kAboveBottomM && bottom <= carrier_top) riders.insert(box.name);
  }
  return riders;
}

}  // namespace exs2d::cell
