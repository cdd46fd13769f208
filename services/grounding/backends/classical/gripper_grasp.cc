#include "services/grounding/backends/classical/gripper_grasp.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"

namespace exs2d::grounding {
namespace {

// 2.5° between candidate closing directions; the closing line may pass this far beside the centroid, in
// steps of two pixels (a grasp through the centroid first: the least torque on the pads).
constexpr int kYawSteps = 72;
constexpr double kMaxOffsetM = 0.015;

using Corners = std::array<Eigen::Vector2d, 4>;

Corners RectangleCorners(const Eigen::Vector2d& center, double yaw, const Eigen::Vector2d& half) {
  const Eigen::Vector2d u(std::cos(yaw), std::sin(yaw));
  const Eigen::Vector2d v(-u.y(), u.x());
  return {center + half.x() * u + half.y() * v, center - half.x() * u + half.y() * v,
          center - half.x() * u - half.y() * v, center + half.x() * u - half.y() * v};
}

double PointSegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double length2 = ab.squaredNorm();
  const double t = length2 > 0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// Signed gap between two convex quadrilaterals: the distance when apart, minus the smallest overlap along a
// separating-axis candidate when they overlap.
double SignedGap(const Corners& a, const Corners& b) {
  double min_overlap = std::numeric_limits<double>::infinity();
  bool separated = false;
  for (const Corners* poly : {&a, &b}) {
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector2d edge = (*poly)[i + 1] - (*poly)[i];
      const Eigen::Vector2d axis = Eigen::Vector2d(-edge.y(), edge.x()).normalized();
      double a_min = std::numeric_limits<double>::infinity(), a_max = -a_min;
      double b_min = a_min, b_max = -a_min;
      for (const Eigen::Vector2d& p : a)
        a_min = std::min(a_min, p.dot(axis)), a_max = std::max(a_max, p.dot(axis));
      for (const Eigen::Vector2d& p : b)
        b_min = std::min(b_min, p.dot(axis)), b_max = std::max(b_max, p.dot(axis));
      const double overlap = std::min(a_max, b_max) - std::max(a_min, b_min);
      if (overlap <= 0) separated = true;
      min_overlap = std::min(min_overlap, overlap);
    }
  }
  if (!separated) return -min_overlap;
  double gap = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      gap = std::min(gap, PointSegmentDistance(a[i], b[j], b[(j + 1) % 4]));
      gap = std::min(gap, PointSegmentDistance(b[i], a[j], a[(j + 1) % 4]));
    }
  }
  return gap;
}

}  // namespace

absl::StatusOr<GripperGraspPlanner> GripperGraspPlanner::Create(const GripperGeometry& geometry) {
  auto bad = [](const char* field, double value, const char* range) {
    return absl::InvalidArgumentError(absl::StrCat("gripper.", field, ": ", value, " must be in ", range));
  };
  const GripperGeometry& g = geometry;
  if (!(g.stroke_m > 0 && g.stroke_m <= 0.25)) return bad("stroke_m", g.stroke_m, "(0, 0.25]");
  if (!(g.finger_width_m > 0 && g.finger_width_m <= 0.1))
    return bad("finger_width_m", g.finger_width_m, "(0, 0.1]");
  if (!(g.finger_thickness_m > 0 && g.finger_thickness_m <= 0.05)) {
    return bad("finger_thickness_m", g.finger_thickness_m, "(0, 0.05]");
  }
  if (!(g.grasp_depth_m > 0 && g.grasp_depth_m <= 0.2))
    return bad("grasp_depth_m", g.grasp_depth_m, "(0, 0.2]");
  if (!(g.clearance_m >= 0 && g.clearance_m <= 0.05)) return bad("clearance_m", g.clearance_m, "[0, 0.05]");
  if (!(g.contact_margin_m >= 0 && 2 * g.contact_margin_m < g.stroke_m)) {
    return bad("contact_margin_m", g.contact_margin_m, "[0, stroke_m / 2)");
  }
  return GripperGraspPlanner(geometry);
}

std::vector<std::vector<Eigen::Vector2d>> GripperGraspPlanner::FingerFootprints(
    const Eigen::Vector2d& center_m, double yaw_rad, double grow_m) const {
  const Eigen::Vector2d u(std::cos(yaw_rad), std::sin(yaw_rad));
  const double reach = 0.5 * geometry_.stroke_m + 0.5 * geometry_.finger_thickness_m;
  const Eigen::Vector2d half(0.5 * geometry_.finger_thickness_m + grow_m,
                             0.5 * geometry_.finger_width_m + grow_m);
  std::vector<std::vector<Eigen::Vector2d>> out;
  for (double side : {-1.0, 1.0}) {
    const Corners c = RectangleCorners(center_m + side * reach * u, yaw_rad, half);
    out.emplace_back(c.begin(), c.end());
  }
  return out;
}

double GripperGraspPlanner::FingerClearance(const Eigen::Vector2d& center_m, double yaw_rad,
                                            double tip_height_m,
                                            const std::vector<GraspObstacle>& obstacles) const {
  double clearance = std::numeric_limits<double>::infinity();
  const std::vector<std::vector<Eigen::Vector2d>> fingers = FingerFootprints(center_m, yaw_rad, 0.0);
  for (const GraspObstacle& obstacle : obstacles) {
    if (!(obstacle.top_m > tip_height_m)) continue;
    const Corners box = RectangleCorners(obstacle.center_m, obstacle.yaw_rad, 0.5 * obstacle.size_m);
    for (const std::vector<Eigen::Vector2d>& f : fingers) {
      clearance = std::min(clearance, SignedGap({f[0], f[1], f[2], f[3]}, box));
    }
  }
  return clearance;
}

std::vector<GripperGrasp> GripperGraspPlanner::Candidates(const std::vector<Eigen::Vector2d>& points,
                                                          double pixel_m, double tip_height_m,
                                                          const std::vector<GraspObstacle>& obstacles) const {
  std::vector<GripperGrasp> out;
  if (points.empty() || !(pixel_m > 0)) return out;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  const double half_pad = 0.5 * geometry_.finger_width_m;
  const double max_width = geometry_.stroke_m - 2 * geometry_.contact_margin_m;
  std::vector<double> offsets = {0.0};
  for (double s = 2 * pixel_m; s <= kMaxOffsetM + 1e-9; s += 2 * pixel_m) {
    offsets.push_back(s);
    offsets.push_back(-s);
  }
  std::vector<double> along(points.size()), across(points.size());
  for (int step = 0; step < kYawSteps; ++step) {
    const double yaw = M_PI * step / kYawSteps;
    const Eigen::Vector2d u(std::cos(yaw), std::sin(yaw));
    const Eigen::Vector2d v(-u.y(), u.x());
    double across_min = std::numeric_limits<double>::infinity(), across_max = -across_min;
    for (size_t i = 0; i < points.size(); ++i) {
      along[i] = (points[i] - centroid).dot(u);
      across[i] = (points[i] - centroid).dot(v);
      across_min = std::min(across_min, across[i]);
      across_max = std::max(across_max, across[i]);
    }
    for (double s : offsets) {
      // The contacts within the pad's band, and within the band a pixel wider and a pixel narrower: a line
      // whose contacts move by more than a pixel between those (a stroke grazing the pad's edge) is refused,
      // since a pixel of mask error there moves the contact, and the object with it, by centimetres.
      double a_min = std::numeric_limits<double>::infinity(), a_max = -a_min;
      double wide_min = a_min, wide_max = a_max, narrow_min = a_min, narrow_max = a_max;
      int in_band = 0;
      for (size_t i = 0; i < points.size(); ++i) {
        const double d = std::abs(across[i] - s);
        if (d > half_pad + pixel_m) continue;
        wide_min = std::min(wide_min, along[i]);
        wide_max = std::max(wide_max, along[i]);
        if (d > half_pad) continue;
        ++in_band;
        a_min = std::min(a_min, along[i]);
        a_max = std::max(a_max, along[i]);
        if (d > half_pad - pixel_m) continue;
        narrow_min = std::min(narrow_min, along[i]);
        narrow_max = std::max(narrow_max, along[i]);
      }
      if (in_band < 2 || !(narrow_min <= narrow_max)) continue;
      if (narrow_min - wide_min > 1.5 * pixel_m || wide_max - narrow_max > 1.5 * pixel_m) continue;
      a_min = wide_min, a_max = wide_max;
      const double width = a_max - a_min + pixel_m;  // Pixel centres to the cells' outer edges.
      if (width > max_width) continue;
      GripperGrasp grasp;
      grasp.center_m = centroid + s * v + 0.5 * (a_min + a_max) * u;
      grasp.yaw_rad = yaw;
      grasp.width_m = width;
      grasp.across_m = across_max - across_min + pixel_m;
      grasp.offset_m = std::abs(s);
      grasp.clearance_m = FingerClearance(grasp.center_m, yaw, tip_height_m, obstacles);
      if (grasp.clearance_m < geometry_.clearance_m) continue;
      out.push_back(grasp);
    }
  }
  // Narrow, and near the centroid: the pads then carry little torque, and the tool stays over the middle
  // of the object's box (where a planner expects the object it holds).
  auto cost = [&centroid](const GripperGrasp& g) { return g.width_m + 3.0 * (g.center_m - centroid).norm(); };
  std::stable_sort(out.begin(), out.end(),
                   [&cost](const GripperGrasp& a, const GripperGrasp& b) { return cost(a) < cost(b); });
  return out;
}

}  // namespace exs2d::grounding
