#include "sim/tasks/stroke_geometry.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace exs2d::sim::tasks {
namespace {

Eigen::Vector2d Axis(double yaw_rad) { return Eigen::Vector2d(std::cos(yaw_rad), std::sin(yaw_rad)); }

}  // namespace

Stroke Segment(double x0, double y0, double x1, double y1, double width) {
  Stroke stroke;
  const Eigen::Vector2d start(x0, y0);
  const Eigen::Vector2d end(x1, y1);
  const Eigen::Vector2d delta = end - start;
  stroke.center_m = 0.5 * (start + end);
  stroke.length_m = delta.norm() + width;
  stroke.width_m = width;
  stroke.yaw_rad = delta.norm() > 0.0 ? std::atan2(delta.y(), delta.x()) : 0.0;
  return stroke;
}

GeometryBox StrokeToBox(const Stroke& stroke, double z_bottom_m, double height_m, bool collides,
                        double inflate_m) {
  GeometryBox box;
  box.center_m = Eigen::Vector3d(stroke.center_m.x(), stroke.center_m.y(), z_bottom_m + 0.5 * height_m);
  box.half_extents_m =
      Eigen::Vector3d(0.5 * stroke.length_m + inflate_m, 0.5 * stroke.width_m + inflate_m, 0.5 * height_m);
  box.yaw_rad = stroke.yaw_rad;
  box.collides = collides;
  return box;
}

std::vector<Eigen::Vector2d> StrokeCorners(const Stroke& stroke) {
  const Eigen::Vector2d along = Axis(stroke.yaw_rad) * (0.5 * stroke.length_m);
  const Eigen::Vector2d across = Axis(stroke.yaw_rad + M_PI_2) * (0.5 * stroke.width_m);
  return {stroke.center_m - along - across, stroke.center_m + along - across,
          stroke.center_m + along + across, stroke.center_m - along + across};
}

bool StrokesContain(const std::vector<Stroke>& strokes, const Eigen::Vector2d& point) {
  for (const Stroke& stroke : strokes) {
    const Eigen::Vector2d local = point - stroke.center_m;
    const double along = local.dot(Axis(stroke.yaw_rad));
    const double across = local.dot(Axis(stroke.yaw_rad + M_PI_2));
    if (std::abs(along) <= 0.5 * stroke.length_m && std::abs(across) <= 0.5 * stroke.width_m) return true;
  }
  return false;
}

std::pair<Eigen::Vector2d, Eigen::Vector2d> StrokesBounds(const std::vector<Stroke>& strokes) {
  Eigen::Vector2d low = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d high = -low;
  for (const Stroke& stroke : strokes) {
    for (const Eigen::Vector2d& corner : StrokeCorners(stroke)) {
      low = low.cwiseMin(corner);
      high = high.cwiseMax(corner);
    }
  }
  if (strokes.empty()) return {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  return {low, high};
}

std::vector<Stroke> MirrorTopBottom(const std::vector<Stroke>& strokes) {
  std::vector<Stroke> mirrored = strokes;
  for (Stroke& stroke : mirrored) {
    stroke.center_m.y() = -stroke.center_m.y();
    stroke.yaw_rad = -stroke.yaw_rad;
  }
  return mirrored;
}

std::vector<Stroke> MirrorLeftRight(const std::vector<Stroke>& strokes) {
  std::vector<Stroke> mirrored = strokes;
  for (Stroke& stroke : mirrored) {
    stroke.center_m.x() = -stroke.center_m.x();
    stroke.yaw_rad = M_PI - stroke.yaw_rad;
  }
  return mirrored;
}

std::vector<Stroke> Rotate(const std::vector<Stroke>& strokes, double angle_rad) {
  const Eigen::Rotation2Dd rotation(angle_rad);
  std::vector<Stroke> rotated = strokes;
  for (Stroke& stroke : rotated) {
    stroke.center_m = rotation * stroke.center_m;
    stroke.yaw_rad += angle_rad;
  }
  return rotated;
}

double RasterIoU(const std::vector<Stroke>& a, const std::vector<Stroke>& b, double cell_m) {
  const auto [a_low, a_high] = StrokesBounds(a);
  const auto [b_low, b_high] = StrokesBounds(b);
  const double extent = std::max({a_low.cwiseAbs().maxCoeff(), a_high.cwiseAbs().maxCoeff(),
                                  b_low.cwiseAbs().maxCoeff(), b_high.cwiseAbs().maxCoeff()});
  const int half_cells = static_cast<int>(std::ceil(extent / cell_m)) + 1;
  long both = 0;
  long either = 0;
  for (int i = -half_cells; i < half_cells; ++i) {
    for (int j = -half_cells; j < half_cells; ++j) {
      const Eigen::Vector2d point((i + 0.5) * cell_m, (j + 0.5) * cell_m);
      const bool in_a = StrokesContain(a, point);
      const bool in_b = StrokesContain(b, point);
      both += (in_a && in_b) ? 1 : 0;
      either += (in_a || in_b) ? 1 : 0;
    }
  }
  return either == 0 ? 1.0 : static_cast<double>(both) / static_cast<double>(either);
}

std::vector<Eigen::Vector3d> SampleBoxPoints(const std::vector<GeometryBox>& boxes, double spacing_m) {
  std::vector<Eigen::Vector3d> points;
  for (const GeometryBox& box : boxes) {
    const int nx = std::max(1, static_cast<int>(std::lround(2.0 * box.half_extents_m.x() / spacing_m)));
    const int ny = std::max(1, static_cast<int>(std::lround(2.0 * box.half_extents_m.y() / spacing_m)));
    const Eigen::Vector2d along = Axis(box.yaw_rad);
    const Eigen::Vector2d across = Axis(box.yaw_rad + M_PI_2);
    for (int i = 0; i < nx; ++i) {
      for (int j = 0; j < ny; ++j) {
        const double u = ((i + 0.5) / nx - 0.5) * 2.0 * box.half_extents_m.x();
        const double v = ((j + 0.5) / ny - 0.5) * 2.0 * box.half_extents_m.y();
        const Eigen::Vector2d xy = box.center_m.head<2>() + u * along + v * across;
        points.emplace_back(xy.x(), xy.y(), box.center_m.z());
      }
    }
  }
  return points;
}

Eigen::Vector2d StrokeGraspPoint(const std::vector<Stroke>& strokes) {
  if (strokes.empty()) return Eigen::Vector2d::Zero();
  const auto [low, high] = StrokesBounds(strokes);
  constexpr double kCell = 0.001;  // The centroid only seeds the nearest-stroke search.
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  long count = 0;
  for (double x = low.x() + 0.5 * kCell; x < high.x(); x += kCell) {
    for (double y = low.y() + 0.5 * kCell; y < high.y(); y += kCell) {
      if (StrokesContain(strokes, Eigen::Vector2d(x, y))) {
        sum += Eigen::Vector2d(x, y);
        ++count;
      }
    }
  }
  const Eigen::Vector2d centroid =
      count > 0 ? Eigen::Vector2d(sum / static_cast<double>(count)) : Eigen::Vector2d(0.5 * (low + high));
  Eigen::Vector2d best = strokes.front().center_m;
  double best_distance = std::numeric_limits<double>::infinity();
  for (const Stroke& stroke : strokes) {
    const double half_span = 0.5 * std::max(0.0, stroke.length_m - stroke.width_m);
    const Eigen::Vector2d axis = Axis(stroke.yaw_rad);
    const double t = std::clamp((centroid - stroke.center_m).dot(axis), -half_span, half_span);
    const Eigen::Vector2d candidate = stroke.center_m + t * axis;
    const double distance = (candidate - centroid).norm();
    if (distance < best_distance - 1e-9) {
      best_distance = distance;
      best = candidate;
    }
  }
  return best;
}

}  // namespace exs2d::sim::tasks
