#include "sim/tasks/footprint_sampler.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace exs2d::sim::tasks {
namespace {

Eigen::Vector2d Axis(double yaw_rad) { return Eigen::Vector2d(std::cos(yaw_rad), std::sin(yaw_rad)); }

// Half-length of the rectangle's projection on a unit axis.
double ProjectedRadius(const OrientedRect& rect, const Eigen::Vector2d& axis) {
  return rect.half_extents_m.x() * std::abs(Axis(rect.yaw_rad).dot(axis)) +
         rect.half_extents_m.y() * std::abs(Axis(rect.yaw_rad + M_PI_2).dot(axis));
}

}  // namespace

Footprint FootprintOf(const std::vector<GeometryBox>& boxes) {
  Footprint footprint;
  if (boxes.empty()) return footprint;
  Eigen::Vector2d low = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d high = -low;
  for (const GeometryBox& box : boxes) {
    const OrientedRect rect{box.center_m.head<2>(), box.half_extents_m.head<2>(), box.yaw_rad};
    for (const Eigen::Vector2d& corner : RectCorners(rect)) {
      low = low.cwiseMin(corner);
      high = high.cwiseMax(corner);
    }
  }
  footprint.center_offset_m = 0.5 * (low + high);
  footprint.half_extents_m = 0.5 * (high - low);
  return footprint;
}

OrientedRect PlaceFootprint(const Footprint& footprint, const domain::Se2Pose& pose) {
  OrientedRect rect;
  rect.center_m =
      Eigen::Vector2d(pose.x_m, pose.y_m) + Eigen::Rotation2Dd(pose.yaw_rad) * footprint.center_offset_m;
  rect.half_extents_m = footprint.half_extents_m;
  rect.yaw_rad = pose.yaw_rad;
  return rect;
}

std::array<Eigen::Vector2d, 4> RectCorners(const OrientedRect& rect) {
  const Eigen::Vector2d along = Axis(rect.yaw_rad) * rect.half_extents_m.x();
  const Eigen::Vector2d across = Axis(rect.yaw_rad + M_PI_2) * rect.half_extents_m.y();
  return {rect.center_m - along - across, rect.center_m + along - across, rect.center_m + along + across,
          rect.center_m - along + across};
}

bool RectsOverlap(const OrientedRect& a, const OrientedRect& b, double gap_m) {
  const Eigen::Vector2d offset = b.center_m - a.center_m;
  const Eigen::Vector2d axes[] = {Axis(a.yaw_rad), Axis(a.yaw_rad + M_PI_2), Axis(b.yaw_rad),
                                  Axis(b.yaw_rad + M_PI_2)};
  for (const Eigen::Vector2d& axis : axes) {
    if (std::abs(offset.dot(axis)) >= ProjectedRadius(a, axis) + ProjectedRadius(b, axis) + gap_m)
      return false;
  }
  return true;
}

bool RectInside(const OrientedRect& rect, const Workspace& workspace, double margin_m) {
  for (const Eigen::Vector2d& corner : RectCorners(rect)) {
    if (corner.x() < workspace.x_min_m + margin_m || corner.x() > workspace.x_max_m - margin_m ||
        corner.y() < workspace.y_min_m + margin_m || corner.y() > workspace.y_max_m - margin_m) {
      return false;
    }
  }
  return true;
}

FootprintSampler::FootprintSampler(const Workspace& workspace, double gap_m, double edge_margin_m)
    : workspace_(workspace), gap_m_(gap_m), edge_margin_m_(edge_margin_m) {}

std::optional<domain::Se2Pose> FootprintSampler::Place(const Footprint& footprint, SeededRandom& random,
                                                       int max_attempts) {
  for (int attempt = 0; attempt < max_attempts; ++attempt) {
    domain::Se2Pose pose;
    pose.x_m = random.Uniform(workspace_.x_min_m, workspace_.x_max_m);
    pose.y_m = random.Uniform(workspace_.y_min_m, workspace_.y_max_m);
    pose.yaw_rad = random.Uniform(-M_PI, M_PI);
    const OrientedRect rect = PlaceFootprint(footprint, pose);
    if (!RectInside(rect, workspace_, edge_margin_m_)) continue;
    const bool collides = std::any_of(placed_.begin(), placed_.end(), [&](const OrientedRect& other) {
      return RectsOverlap(rect, other, gap_m_);
    });
    if (collides) continue;
    placed_.push_back(rect);
    return pose;
  }
  return std::nullopt;
}

bool LayoutOnTable(std::vector<TaskObject>& objects, const Workspace& workspace, SeededRandom& random,
                   int scene_attempts, int per_object_attempts) {
  for (int attempt = 0; attempt < scene_attempts; ++attempt) {
    FootprintSampler sampler(workspace, kObjectGapM, kWorkspaceMarginM);
    bool all_placed = true;
    for (TaskObject& object : objects) {
      if (!object.support_id.empty()) continue;
      const std::optional<domain::Se2Pose> pose =
          sampler.Place(FootprintOf(object.boxes), random, per_object_attempts);
      if (!pose.has_value()) {
        all_placed = false;
        break;
      }
      object.pose = *pose;
      object.z_m = 0.0;
    }
    if (all_placed) return true;
  }
  return false;
}

}  // namespace exs2d::sim::tasks
